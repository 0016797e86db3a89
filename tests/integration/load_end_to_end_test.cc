// Load on the real daemon (issue 17, reliability): 100 clients at once for a bounded time, each
// pipelining status / subscribe / goto / cancel with request ids, on the simulated robot with a
// small map (so some gotos really start, take the devices and are cancelled). Every client must get
// every reply, in order; the daemon must not crash or stall and its memory must stay bounded; a
// subscriber that never reads must miss events (counted) instead of being buffered without limit,
// and one that never reads its replies must be disconnected, while the others keep being answered.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <thread>

#include "daemon/client.h"
#include "navigation/topological_map.h"
#include "tests/integration/support/daemon_under_test.h"
#include "tests/support/random_descriptors.h"
#include "tests/support/wait_until.h"

namespace robotd {
namespace load_end_to_end_test {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr int kClients = 100;
// The load lasts kLoadSeconds. The sanitizer builds run the same 100 clients for a shorter time:
// they check the same code paths for memory and thread errors, at a tenth of the speed or less (a
// round of four requests for 100 clients takes seconds there), so they also get longer timeouts,
// a looser promptness bound and fewer gotos to see.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr double kLoadSeconds = 4;
constexpr double kReplyTimeoutS = 120;  // no reply within this: a stall
constexpr double kPromptS = 30;         // bound on the p99 of the reply latency
constexpr int kMinGotos = 1;
#else
constexpr double kLoadSeconds = 12;
constexpr double kReplyTimeoutS = 20;
constexpr double kPromptS = 2;  // measured p99 20-60 ms on a loaded 2-core machine
constexpr int kMinGotos = 3;
#endif

// A status field of /proc/<pid>/status in KiB ("VmRSS", "VmHWM"); 0 when it cannot be read.
size_t ProcStatusKiB(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field + ":", 0) == 0) return std::stoul(line.substr(field.size() + 1));
  }
  return 0;
}

// What one client saw.
struct Tally {
  int requests = 0, replies = 0, events = 0;
  int gotos_accepted = 0, gotos_busy = 0, own_cancels = 0, goals_ended = 0;
  std::vector<double> reply_s;  // from sending a batch to each of its replies
  std::string failure;          // the first thing that went wrong, empty if nothing
};

class LoadEndToEnd : public test_support::DaemonTest {
 protected:
  void SetUp() override {
    // A map of two nodes with random place features: a goto to one of them takes the devices and
    // starts its localization panorama for real (and would fail to localize if not cancelled).
    std::filesystem::create_directories(dir_ / "data");
    navigation::TopologicalMap map;
    for (int n = 0; n < 2; ++n) {
      navigation::MapNode node;
      node.name = "node" + std::to_string(n);
      node.signature.descriptors = test_support::RandomUnitDescriptors(300, 17 + n);
      node.signature.features.resize(300);
      node.capture_time_s = 1000 + n;
      map.AddNode(std::move(node));
    }
    map.Link("node0", "node1", 1.0);
    map.Save(dir_ / "data" / "map.rbtmap");
    // The simulated robot as in the goto test (small frames, a brisk PTU, 3x simulated time), a
    // 5 Hz camera and no recognition (the CPU goes to the clients and the server), stats every
    // 50 ms (a busy stream) and room for the 100 clients plus the slow ones.
    std::ofstream(config_) << "[daemon]\nlog_level = \"info\"\nmax_clients = 128\n"
                           << "[scheduler]\nstats_period_s = 0.05\n"
                           << "[camera]\ndriver = \"sim\"\nrate_hz = 5\nwidth_px = 320\nheight_px = "
                              "240\nfocal_length_px = 386.25\n"
                           << "[ptu]\ndriver = \"sim\"\nspeed_steps_s = 2500\nacceleration_steps_s2 = 8000\n"
                           << "[base]\ndriver = \"sim\"\n[heading]\ndriver = \"sim\"\n"
                           << "[sim]\nworld = \"" << ROBOTD_SOURCE_DIR
                           << "/config/worlds/multi_room.toml\"\ntime_scale = 3.0\n"
                           << "[navigation]\ndetectors = \"M\"\nframe_timeout_s = 6\n"
                           << "[recognition]\nenabled = false\n";
    StartDaemon();
  }

  // One client until `deadline`: rounds of four pipelined requests (status, subscribe, goto,
  // cancel), each reply checked against the id it must carry; a client whose goto was accepted
  // watches its goal for a moment and cancels it in the next round. After the deadline it waits
  // for the final event of each goal it started.
  void RunClient(int index, Clock::time_point deadline, Tally& tally) {
    try {
      Client client(socket_);
      uint64_t next_id = 1;
      uint64_t to_cancel = 0;  // a goal of this client to cancel in the next round; goal ids start at 1
      std::set<uint64_t> open_goals;
      const auto timeout =
          std::chrono::duration_cast<milliseconds>(std::chrono::duration<double>(kReplyTimeoutS));
      auto handle_event = [&](const json& message) {
        ++tally.events;
        if (message["event"] != "nav") return;
        const json& data = message["data"];
        const std::string state = data.value("state", "");
        if (state == "succeeded" || state == "failed" || state == "cancelled") {
          if (open_goals.erase(data.value("goal_id", uint64_t{0})) > 0) ++tally.goals_ended;
        }
      };
      // At least one round, also for a client whose connection the daemon accepted late.
      for (bool first_round = true; (first_round || Clock::now() < deadline) && tally.failure.empty();
           first_round = false) {
        const uint64_t first = next_id;
        std::vector<std::string> cmds;
        std::string batch;
        auto add = [&](const std::string& cmd, const json& args) {
          batch += json{{"id", next_id++}, {"cmd", cmd}, {"args", args}}.dump() + "\n";
          cmds.push_back(cmd);
        };
        add("status", json::object());
        add("subscribe", {{"streams", index % 2 == 0 ? json{"nav", "stats"} : json{"nav"}}});
        // One in ten asks for a node the map does not have: accepted, then failed no_path.
        add("goto", {{"node", index % 10 == 0 ? "nowhere" : (index % 2 ? "node0" : "node1")}});
        const bool own_cancel = to_cancel != 0;
        add("cancel", {{"goal_id", own_cancel ? to_cancel : uint64_t{1000000} + index}});
        to_cancel = 0;
        const auto sent = Clock::now();
        client.SendRaw(batch);
        tally.requests += static_cast<int>(cmds.size());
        for (uint64_t expected = first; expected < next_id;) {
          std::optional<json> message = client.NextMessage(timeout);
          if (!message) {
            tally.failure = "no reply to request " + std::to_string(expected) + " (" +
                            cmds[expected - first] + ") within " + std::to_string(kReplyTimeoutS) + " s";
            return;
          }
          if (message->contains("event")) {
            handle_event(*message);
            continue;
          }
          if ((*message)["id"] != expected) {
            tally.failure =
                "reply out of order: expected id " + std::to_string(expected) + ", got " + message->dump();
            return;
          }
          tally.reply_s.push_back(std::chrono::duration<double>(Clock::now() - sent).count());
          ++tally.replies;
          const std::string& cmd = cmds[expected - first];
          const bool ok = message->value("ok", false);
          const std::string code = ok ? "" : (*message)["error"].value("code", "");
          if (cmd == "goto") {
            if (ok) {
              ++tally.gotos_accepted;
              const uint64_t goal = (*message)["result"]["goal_id"].get<uint64_t>();
              open_goals.insert(goal);
              to_cancel = goal;
            } else if (code == "busy") {
              ++tally.gotos_busy;
            } else {
              tally.failure = "goto: " + message->dump();
            }
          } else if (cmd == "cancel") {
            // Its own goal may have ended by itself already (no_path comes at once).
            if (ok && own_cancel) ++tally.own_cancels;
            if (!(ok && own_cancel) && code != "not_found") tally.failure = "cancel: " + message->dump();
          } else if (!ok) {
            tally.failure = cmd + ": " + message->dump();
          }
          ++expected;
        }
        // A goal of this client runs for a moment (its panorama starts) before the next round
        // cancels it.
        if (to_cancel != 0) {
          const auto watch_until = Clock::now() + milliseconds(300);
          while (Clock::now() < watch_until) {
            if (std::optional<json> message = client.NextMessage(milliseconds(20))) {
              if (message->contains("event")) handle_event(*message);
            }
          }
        }
      }
      if (to_cancel != 0) {
        const json cancelled = client.Call("cancel", {{"goal_id", to_cancel}}, timeout);
        if (cancelled.value("ok", false)) ++tally.own_cancels;
      }
      // Events may still be queued behind the replies: every goal it started must end.
      const auto end_wait = Clock::now() + std::chrono::duration<double>(kReplyTimeoutS);
      while (!open_goals.empty() && Clock::now() < end_wait) {
        if (std::optional<json> message = client.NextMessage(milliseconds(100))) {
          if (message->contains("event")) handle_event(*message);
        }
      }
      if (!open_goals.empty() && tally.failure.empty()) {
        tally.failure = "goal " + std::to_string(*open_goals.begin()) + " never ended";
      }
    } catch (const std::exception& error) {
      if (tally.failure.empty()) tally.failure = error.what();
    }
  }
};

TEST_F(LoadEndToEnd, HundredClientsGetEveryReplyInOrderAndSlowOnesAreBounded) {
  const pid_t pid = daemon_->pid();
  // The baseline: the daemon up, its map loaded, one status answered.
  const size_t rss_before_kib = ProcStatusKiB(pid, "VmRSS");
  ASSERT_GT(rss_before_kib, 0u);

  // The slow subscriber: it subscribes to every stream, then pipelines more `help` requests than
  // the event backlog limit (1 MiB) holds in replies (yet less than the disconnect limit, 8 MiB) and
  // never reads again: from then on it can only miss events.
  std::optional<Client> slow;
  slow.emplace(socket_);
  ASSERT_TRUE(slow->Call("subscribe", {{"streams", {"stats", "nav", "detections"}}}, milliseconds(5000))
                  .value("ok", false));
  const size_t help_bytes =
      Client(socket_).Call("help", json::object(), milliseconds(5000)).dump().size() + 1;
  const size_t help_requests = (3u << 20) / help_bytes + 1;
  {
    std::string batch;
    for (size_t i = 0; i < help_requests; ++i) batch += json{{"id", 100 + i}, {"cmd", "help"}}.dump() + "\n";
    slow->SendRaw(batch);
  }

  // The hog: sends `help` and never reads its replies, until the daemon disconnects it.
  std::atomic<bool> hog_disconnected{false};
  std::thread hog([&] {
    try {
      Client client(socket_);
      std::string batch;
      for (int i = 0; i < 64; ++i) batch += json{{"id", i}, {"cmd", "help"}}.dump() + "\n";
      const auto give_up = Clock::now() + std::chrono::duration<double>(kReplyTimeoutS);
      while (Clock::now() < give_up) client.SendRaw(batch);
    } catch (const ClientError&) {
      hog_disconnected = true;  // EPIPE / ECONNRESET: the daemon closed it
    }
  });

  const auto start = Clock::now();
  const auto deadline =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kLoadSeconds));
  std::vector<Tally> tallies(kClients);
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i) clients.emplace_back([&, i] { RunClient(i, deadline, tallies[i]); });
  // The daemon's memory over the load, twice a second.
  std::vector<std::pair<double, size_t>> rss_series;
  std::thread sampler([&] {
    while (Clock::now() < deadline) {
      rss_series.emplace_back(std::chrono::duration<double>(Clock::now() - start).count(),
                              ProcStatusKiB(pid, "VmRSS"));
      std::this_thread::sleep_for(milliseconds(500));
    }
  });
  for (auto& client : clients) client.join();
  hog.join();
  sampler.join();
  const double load_s = std::chrono::duration<double>(Clock::now() - start).count();

  Tally total;
  std::vector<double> reply_s;
  int failed_clients = 0;
  for (int i = 0; i < kClients; ++i) {
    const Tally& t = tallies[i];
    EXPECT_TRUE(t.failure.empty()) << "client " << i << ": " << t.failure;
    if (!t.failure.empty()) ++failed_clients;
    EXPECT_EQ(t.replies, t.requests) << "client " << i;
    EXPECT_GT(t.replies, 0) << "client " << i;
    total.requests += t.requests;
    total.replies += t.replies;
    total.events += t.events;
    total.gotos_accepted += t.gotos_accepted;
    total.gotos_busy += t.gotos_busy;
    total.own_cancels += t.own_cancels;
    total.goals_ended += t.goals_ended;
    reply_s.insert(reply_s.end(), t.reply_s.begin(), t.reply_s.end());
  }
  ASSERT_FALSE(reply_s.empty());
  std::sort(reply_s.begin(), reply_s.end());
  const double p50 = reply_s[reply_s.size() / 2], p99 = reply_s[reply_s.size() * 99 / 100],
               max = reply_s.back();
  // Some gotos really ran and were cancelled; the rest were told busy while one ran.
  EXPECT_GE(total.gotos_accepted, kMinGotos);
  EXPECT_GE(total.own_cancels, 1);
  EXPECT_GT(total.gotos_busy, 0);
  EXPECT_EQ(total.goals_ended, total.gotos_accepted);
  // Replies kept coming promptly for the clients that read, with a slow subscriber and a hog
  // connected: a round of four requests is answered within seconds even on a loaded 2-core
  // machine (the figures are printed).
  EXPECT_LT(p99, kPromptS) << "p50 " << p50 << " s, max " << max << " s";

  // The daemon answers and every loop beats.
  const json status = Client(socket_).Call("status", json::object(), milliseconds(5000));
  ASSERT_TRUE(status.value("ok", false)) << status.dump();
  EXPECT_TRUE(status["result"]["healthy"].get<bool>()) << status["result"]["threads"].dump();
  // It kept its memory. Measured on the optimized build: +53 MiB within the first second, flat from
  // then on (a 36 s run ends at the same figure with three times the requests). About 31 MiB of it
  // is the hog (its 8 MiB backlog, plus the replies to the rest of the read that crossed the limit,
  // in a doubling buffer the allocator keeps after it is freed), the rest the slow subscriber's
  // backlog (~3 MiB), the clients' buffers and the goal threads' allocator arenas. The bounds: 96
  // MiB of growth (a leak of 1 KiB per request would be hundreds of MiB), and the second half of the
  // load adds at most 8 MiB to the first half's largest figure. Not under the sanitizers: ASan keeps
  // freed memory in quarantine (up to 256 MiB) and both shadow what the program allocates.
  const size_t rss_after_kib = ProcStatusKiB(pid, "VmRSS"), rss_peak_kib = ProcStatusKiB(pid, "VmHWM");
  size_t first_half_max_kib = 0, second_half_max_kib = 0;
  for (const auto& [t, kib] : rss_series) {
    size_t& half = t < kLoadSeconds / 2 ? first_half_max_kib : second_half_max_kib;
    half = std::max(half, kib);
  }
#if !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
  EXPECT_LT(rss_after_kib, rss_before_kib + 96 * 1024);
  EXPECT_LT(rss_peak_kib, rss_before_kib + 96 * 1024);
  EXPECT_LE(second_half_max_kib, first_half_max_kib + 8 * 1024);
#endif

  // The hog was disconnected, the slow subscriber was not (its backlog stays under 8 MiB) but
  // missed events; the log counts them when it goes.
  EXPECT_TRUE(hog_disconnected.load());
  EXPECT_NE(Log().find("does not read its replies; disconnecting"), std::string::npos);
  // (The readers normally miss nothing; should one have fallen behind, its line comes first.)
  const std::regex missed_line("client \\d+ missed (\\d+) events \\(too slow\\)");
  auto missed_counts = [&] {
    std::vector<int> counts;
    const std::string log = Log();
    for (std::sregex_iterator it(log.begin(), log.end(), missed_line), end; it != end; ++it) {
      counts.push_back(std::stoi((*it)[1]));
    }
    return counts;
  };
  const size_t readers_missing = missed_counts().size();
  EXPECT_EQ(readers_missing, 0u);
  slow.reset();
  ASSERT_TRUE(test_support::WaitUntil([&] { return missed_counts().size() > readers_missing; }, 5)) << Log();
  const int missed_events = missed_counts().back();
  EXPECT_GT(missed_events, 0);

  daemon_->Signal(SIGTERM);
  const std::optional<int> exit_status = daemon_->Wait(std::chrono::seconds(10));
  ASSERT_TRUE(exit_status.has_value());
  EXPECT_EQ(*exit_status, 0) << Log();
  daemon_.reset();

  std::printf(
      "load: %d clients for %.1f s (%.1f s with the final waits): %d requests, %d replies (p50 %.0f ms, p99 "
      "%.0f ms, "
      "max %.0f ms), %d events; gotos %d accepted, %d busy, %d cancelled by their client; slow subscriber "
      "missed %d "
      "events; daemon RSS %.1f MiB before, %.1f after, peak %.1f\n",
      kClients, kLoadSeconds, load_s, total.requests, total.replies, p50 * 1000, p99 * 1000, max * 1000,
      total.events, total.gotos_accepted, total.gotos_busy, total.own_cancels, missed_events,
      rss_before_kib / 1024.0, rss_after_kib / 1024.0, rss_peak_kib / 1024.0);
  std::printf("daemon RSS during the load (s: MiB):");
  for (const auto& [t, kib] : rss_series) std::printf(" %.1f: %.1f", t, kib / 1024.0);
  std::printf("\n");
  RecordProperty("requests", total.requests);
  RecordProperty("rss_before_kib", static_cast<int>(rss_before_kib));
  RecordProperty("rss_after_kib", static_cast<int>(rss_after_kib));
}

// The daemon on the pattern camera: nothing but the socket under test.
class Pipelining : public test_support::DaemonTest {
 protected:
  void SetUp() override {
    std::ofstream(config_)
        << "[daemon]\nlog_level = \"info\"\n"
        << "[camera]\ndriver = \"pattern\"\nrate_hz = 10\nwidth_px = 160\nheight_px = 120\n";
    StartDaemon();
  }
};

// A client may pipeline as much as it likes as long as it reads its replies: the daemon must send
// them as they are made, so that such a client is not taken for one that does not read (and
// disconnected at daemon.max_backlog_bytes, 8 MiB, having received nothing), and a client that
// floods must not hold the server thread: another client is still answered promptly meanwhile.
TEST_F(Pipelining, AClientThatPipelinesAndReadsGetsEveryReplyWhileOthersStayPrompt) {
  // Requests of ~250 bytes whose replies (unknown_command, naming the command) are ~330: about
  // 13 MB of replies, well over the 8 MiB a client that does not read may have queued.
  constexpr int kRequests = 40000;
  const std::string name = "no_such_command_" + std::string(200, 'x');
  Client flooder(socket_);
  std::atomic<bool> flooding{true};
  std::string send_error;
  std::thread sender([&] {
    try {
      std::string batch;
      for (int i = 1; i <= kRequests; ++i) {
        batch += json{{"id", i}, {"cmd", name}}.dump() + "\n";
        if (batch.size() >= 64 * 1024 || i == kRequests) {
          flooder.SendRaw(batch);
          batch.clear();
        }
      }
    } catch (const std::exception& error) {
      send_error = error.what();
    }
  });
  std::vector<double> probe_ms;
  std::thread probe([&] {
    Client client(socket_);
    while (flooding.load()) {
      const auto sent = Clock::now();
      if (!client.Call("status", json::object(), milliseconds(30000)).value("ok", false)) break;
      probe_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - sent).count());
      std::this_thread::sleep_for(milliseconds(20));
    }
  });
  int received = 0;
  std::string failure;
  try {
    for (int expected = 1; expected <= kRequests; ++expected) {
      std::optional<json> reply = flooder.NextMessage(
          std::chrono::duration_cast<milliseconds>(std::chrono::duration<double>(kReplyTimeoutS)));
      if (!reply) {
        failure = "no reply " + std::to_string(expected) + " within " + std::to_string(kReplyTimeoutS) + " s";
        break;
      }
      if ((*reply)["id"] != expected) {
        failure = "expected reply " + std::to_string(expected) + ", got " + reply->dump();
        break;
      }
      ++received;
    }
  } catch (const ClientError& error) {
    failure = error.what();
  }
  flooding = false;
  sender.join();
  probe.join();
  EXPECT_EQ(received, kRequests) << failure << "; sender: " << send_error;
  EXPECT_EQ(Log().find("does not read its replies"), std::string::npos) << Log();
  ASSERT_FALSE(probe_ms.empty());
  const double probe_max_ms = *std::max_element(probe_ms.begin(), probe_ms.end());
  EXPECT_LT(probe_max_ms, kPromptS * 1000) << probe_ms.size() << " probes";
  std::printf("pipelining: %d of %d replies; a status probe meanwhile: %zu, max %.1f ms\n", received,
              kRequests, probe_ms.size(), probe_max_ms);
}

}  // namespace load_end_to_end_test
}  // namespace robotd
