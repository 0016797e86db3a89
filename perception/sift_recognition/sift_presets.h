#pragma once
// The six configurations the thesis selected (Table 5.2, in increasing time order), by name.
// SURF is not available (OpenCV 4.6 in Debian has no xfeatures2d), so configurations 1 and 2
// use DoG in its place; with that substitution config1 and config3 differ only in min. matches.
#include <string>
#include <string_view>
#include <vector>

#include "perception/sift_recognition/sift_recognizer.h"

namespace robotd::perception {

// "config1" .. "config6" (Table 5.2) and "default" (SiftRecognizerOptions{}: per-detector ratio,
// min. matches 3, NMS, IRLS, heuristics, no RANSAC), "viewpoint" (the default pipeline on the
// detector combination with the best recall per frame cost on real viewpoint changes, issue 18;
// docs/sift_recognition.md "Real photographs"). Throws std::invalid_argument naming the
// known presets for any other name.
SiftRecognizerOptions SiftRecognitionPreset(std::string_view name);
std::vector<std::string> SiftRecognitionPresetNames();
// One line per preset for --help texts: "config4: DoG, ratio 0.8, min 10, NMS, RANSAC+IRLS, heuristics".
std::string DescribeSiftPreset(std::string_view name);

}  // namespace robotd::perception
