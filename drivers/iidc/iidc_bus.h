#pragma once
// The thin seam between the IIDC driver and libdc1394: one virtual call per libdc1394 call the
// driver makes, nothing more. The real implementation (libdc1394_bus.cc) forwards to libdc1394;
// tests use a fake, so the driver's logic runs without a FireWire camera.
// Every call throws IidcError when libdc1394 returns an error.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/iidc/iidc_types.h"

namespace robotd::drivers {

// One opened camera (dc1394camera_t).
class IidcDevice {
 public:
  virtual ~IidcDevice() = default;  // dc1394_camera_free

  virtual IidcCameraId Id() const = 0;
  virtual std::string Vendor() const = 0;
  virtual std::string Model() const = 0;
  virtual bool BModeCapable() const = 0;  // 1394b operation possible

  virtual std::vector<IidcVideoMode> SupportedModes() = 0;  // dc1394_video_get_supported_modes
  virtual std::vector<IidcFramerate> SupportedFramerates(
      IidcVideoMode mode) = 0;                          // ..._get_supported_framerates
  virtual std::vector<IidcFeatureInfo> Features() = 0;  // dc1394_feature_get_all

  virtual void ResetCamera() = 0;                       // dc1394_camera_reset
  virtual void SetOperationMode1394b(bool b_mode) = 0;  // dc1394_video_set_operation_mode
  virtual void SetIsoSpeed(int mbps) = 0;               // dc1394_video_set_iso_speed (100 ... 3200)
  virtual void SetVideoMode(IidcVideoMode mode) = 0;    // dc1394_video_set_mode
  virtual void SetFramerate(IidcFramerate rate) = 0;    // dc1394_video_set_framerate

  virtual void SetFeaturePower(IidcFeature feature, bool on) = 0;              // dc1394_feature_set_power
  virtual void SetFeatureMode(IidcFeature feature, IidcFeatureMode mode) = 0;  // dc1394_feature_set_mode
  virtual void SetFeatureValue(IidcFeature feature, uint32_t value) = 0;       // dc1394_feature_set_value
  virtual void SetWhiteBalance(uint32_t bu, uint32_t rv) = 0;         // dc1394_feature_whitebalance_set_value
  virtual void SetAbsoluteControl(IidcFeature feature, bool on) = 0;  // dc1394_feature_set_absolute_control
  virtual void SetAbsoluteValue(IidcFeature feature, double value) = 0;  // dc1394_feature_set_absolute_value

  virtual void CaptureSetup(int dma_buffers) = 0;  // dc1394_capture_setup(.., DC1394_CAPTURE_FLAGS_DEFAULT)
  virtual void CaptureStop() = 0;                  // dc1394_capture_stop
  virtual void SetTransmission(bool on) = 0;       // dc1394_video_set_transmission
  virtual uint32_t IsoChannel() = 0;               // dc1394_video_get_iso_channel
  virtual uint32_t BandwidthUsage() = 0;           // dc1394_video_get_bandwidth_usage
  virtual void ReleaseAllIso() = 0;                // dc1394_iso_release_all
  virtual void ReleaseIsoChannel(uint32_t channel) = 0;  // dc1394_iso_release_channel
  virtual void ReleaseIsoBandwidth(uint32_t units) = 0;  // dc1394_iso_release_bandwidth
  virtual void ResetBus() = 0;                           // dc1394_reset_bus

  // poll() on dc1394_capture_get_fileno() for at most `timeout`: true when readable. Throws
  // IidcError when the descriptor reports an error or hang-up (the camera went away).
  virtual bool WaitForFrame(Seconds timeout) = 0;
  // dc1394_capture_dequeue with DC1394_CAPTURE_POLICY_POLL: nullopt when no frame is ready.
  virtual std::optional<IidcRawFrame> DequeuePoll() = 0;
  virtual void Enqueue(const IidcRawFrame& frame) = 0;  // dc1394_capture_enqueue
  // Now, in the time base of IidcRawFrame::timestamp_us (Unix time, µs).
  virtual uint64_t UnixTimeMicros() const = 0;
};

// The 1394 bus (dc1394_t).
class IidcBus {
 public:
  virtual ~IidcBus() = default;                                          // dc1394_free
  virtual std::vector<IidcCameraId> Enumerate() = 0;                     // dc1394_camera_enumerate
  virtual std::unique_ptr<IidcDevice> Open(const IidcCameraId& id) = 0;  // dc1394_camera_new_unit
};

// libdc1394 v2. Throws DriverError when libdc1394 cannot start (no 1394 stack, no permission on
// /dev/fw*); the driver calls this again on every reconnect attempt.
std::unique_ptr<IidcBus> MakeLibdc1394Bus();

}  // namespace robotd::drivers
