#include "drivers/serial/serial_port.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "drivers/serial/pseudo_terminal.h"
#include "support/error_of.h"

namespace robotd::drivers {
namespace serial_port_test {

std::string TempLink(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / (name + std::to_string(::getpid()))).string();
}

std::string ReadAll(SerialPort& port, size_t count, Seconds timeout) {
  std::string out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(timeout);
  uint8_t buffer[64];
  while (out.size() < count && std::chrono::steady_clock::now() < deadline) {
    const size_t n = port.Read(buffer, Seconds(0.02));
    out.append(reinterpret_cast<const char*>(buffer), n);
  }
  return out;
}

TEST(SerialPort, PseudoTerminalIsDetectedThroughItsLink) {
  PseudoTerminal pty(TempLink("serial_detect"));
  EXPECT_TRUE(IsPseudoTerminal(pty.Path()));
  EXPECT_TRUE(IsPseudoTerminal(pty.SlavePath()));
  EXPECT_FALSE(IsPseudoTerminal("/dev/null"));
  EXPECT_FALSE(IsPseudoTerminal("/nonexistent/tty"));
}

TEST(SerialPort, BytesPassBothWaysThroughAPty) {
  PseudoTerminal pty(TempLink("serial_bytes"));
  auto port = OpenSerialPort({pty.Path(), 9600, SerialBackend::kAuto});
  EXPECT_EQ(port->Path(), pty.Path());
  port->Write(std::string("pp \r"), Seconds(0.5));
  uint8_t buffer[16];
  std::string got;
  for (int i = 0; i < 50 && got.size() < 4; ++i) got.append(reinterpret_cast<char*>(buffer), pty.Read(buffer, Seconds(0.02)));
  EXPECT_EQ(got, "pp \r");  // raw: no echo, no CR translation
  pty.Write(std::string("* 12\r\n\x01\xff", 8));
  EXPECT_EQ(ReadAll(*port, 8, Seconds(1)), std::string("* 12\r\n\x01\xff", 8));
}

TEST(SerialPort, ReadTimesOutWithNothing) {
  PseudoTerminal pty;
  auto port = OpenSerialPort({pty.Path(), 9600, SerialBackend::kTermios});
  uint8_t buffer[8];
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(port->Read(buffer, Seconds(0.05)), 0u);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(waited, 0.04);
  EXPECT_LT(waited, 0.5);
}

TEST(SerialPort, DiscardInputDropsPendingBytes) {
  PseudoTerminal pty;
  auto port = OpenSerialPort({pty.Path(), 9600, SerialBackend::kAuto});
  pty.Write(std::string("stale"));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  port->DiscardInput();
  pty.Write(std::string("x"));
  EXPECT_EQ(ReadAll(*port, 1, Seconds(0.5)), "x");
}

TEST(SerialPort, HangupIsAnErrorNotSilence) {
  PseudoTerminal pty(TempLink("serial_hangup"));
  auto port = OpenSerialPort({pty.Path(), 9600, SerialBackend::kAuto});
  pty.Hangup();
  EXPECT_FALSE(std::filesystem::exists(TempLink("serial_hangup")));
  uint8_t buffer[8];
  EXPECT_THROW(port->Read(buffer, Seconds(0.2)), SerialError);
  // Plugged back in under the same name, a fresh open works.
  pty.Reopen();
  auto again = OpenSerialPort({pty.Path(), 9600, SerialBackend::kAuto});
  pty.Write(std::string("ok"));
  EXPECT_EQ(ReadAll(*again, 2, Seconds(0.5)), "ok");
}

TEST(SerialPort, MissingDeviceNamesThePath) {
  for (SerialBackend backend : {SerialBackend::kAuto, SerialBackend::kTermios, SerialBackend::kLibSerialPort}) {
    EXPECT_THAT(::robotd::test_support::ErrorOf<SerialError>([&] {
                  OpenSerialPort({"/dev/ttyDOESNOTEXIST9", 9600, backend});
                }),
                ::testing::HasSubstr("/dev/ttyDOESNOTEXIST9"));
  }
}

TEST(SerialPort, NonStandardBaudIsRefusedByTermios) {
  PseudoTerminal pty;
  EXPECT_THROW(OpenSerialPort({pty.Path(), 12345, SerialBackend::kTermios}), SerialError);
}

TEST(SerialPort, ConfigKeysAreReadAndValidated) {
  auto doc = ConfigDocument::Parse("[ptu]\nport = \"/dev/ttyUSB0\"\nbaud = 38400\nserial_backend = \"termios\"\n", "t.toml");
  const SerialPortOptions options = ReadSerialPortOptions(doc.Root().Section("ptu"), 9600);
  EXPECT_EQ(options.path, "/dev/ttyUSB0");
  EXPECT_EQ(options.baud, 38400);
  EXPECT_EQ(options.backend, SerialBackend::kTermios);
  auto missing = ConfigDocument::Parse("[ptu]\nbaud = 9600\n", "hw.toml");
  EXPECT_THAT(::robotd::test_support::ErrorOf<ConfigError>(
                  [&] { ReadSerialPortOptions(missing.Root().Section("ptu"), 9600); }),
              ::testing::HasSubstr("ptu.port"));
}

}  // namespace serial_port_test
}  // namespace robotd::drivers
