#pragma once
// Features of an unwrapped 360-degree panorama (one image whose columns sweep the full circle),
// as ideal panoramic cameras and public grid databases give them (BoB robotics' ImageDatabase,
// Vardy's and the ant-world panoramas), turned into a PlaceSignature by the conventions of
// place_signature.h. The sweep-and-stitch path of the robot builds its signature from shots
// instead (panorama acquisition); both feed ALV homing the same way (ch. 4.3.2-4.3.3).
#include <opencv2/core.hpp>
#include <string>

#include "navigation/place_signature.h"
#include "perception/features/feature_options.h"

namespace robotd::navigation {

// How pixels of an unwrapped panorama map to bearings and elevations.
struct UnwrappedPanoramaGeometry {
  enum class Vertical {
    kCylindrical,      // row offset from the horizon proportional to tan(elevation) (a cylinder)
    kEquirectangular,  // row offset proportional to the elevation itself
  };
  Vertical vertical = Vertical::kCylindrical;
  // Column of bearing 0 (the robot's forward direction); < 0 means the image centre (width / 2).
  // Bearings grow to the left (counter-clockwise), i.e. towards smaller columns.
  double forward_column_px = -1;
  double horizon_row_px = -1;  // row of elevation 0; < 0 means the image centre (height / 2)
  // Vertical scale: pixels per unit tan(elevation) (cylindrical) or per radian (equirectangular);
  // <= 0 means square pixels at the horizon: width / (2 pi).
  double vertical_scale_px = -1;

  double BearingRad(double column_px, int width_px) const;
  double ElevationRad(double row_px, int width_px, int height_px) const;
};

struct UnwrappedFeatureOptions {
  std::string detectors =
      "M";  // thesis ch. 4.3.2: MSER ("M") or DoG ("D"); any combination of DetectFeatures
  perception::FeatureOptions features;
  // Columns copied from the other end on each side before detection, so regions across the seam
  // are found once and whole; features centred in the copies are dropped. Pixels.
  int wrap_margin_px = 40;

  void Check() const;
};

// Detects features on the panorama (grey or BGR 8-bit) and places them on the cylinder.
PlaceSignature SignatureFromUnwrappedPanorama(const cv::Mat& image, const UnwrappedPanoramaGeometry& geometry,
                                              const UnwrappedFeatureOptions& options);

}  // namespace robotd::navigation
