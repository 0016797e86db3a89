#pragma once
// Training of a vocabulary-tree object recognizer from model images and background images
// (thesis ch. 6): features of every document, a tree trained on all of their descriptors (Lowe's
// byte encoding), and a database whose documents are
//   - per model image, several versions of it: scaled so the longer side takes each of
//     `model_sides_px` (windows in a frame see the object at that size, and DoG finds different
//     features at different sizes) and squeezed horizontally by each of `model_squeezes` (a
//     poster seen obliquely is foreshortened); the thesis found only "training images of good
//     quality with different sizes and viewpoints" acceptable;
//   - windows of background images that (almost) miss every object box given for that image,
//     labelled `background_label` (the thesis blames poor background modelling for its false
//     positives). Their features are those of the whole image, as the detector sees a frame.
// Nothing here reads files: the caller supplies images (evaluate_recognition reads a sequence's
// model images and the frames of a separate training sequence).
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/cancellation.h"
#include "perception/features/feature_options.h"
#include "perception/vocabulary_tree/vocabulary_database.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"

namespace robotd::perception {

struct LabelledImage {
  std::string label;  // object name; several images may share one
  cv::Mat image;      // 8-bit grey or BGR
};

struct BackgroundImage {
  cv::Mat image;                    // 8-bit grey or BGR, e.g. a frame of a training sequence
  std::vector<cv::Rect2d> objects;  // boxes of objects in it: no background window covers them
};

struct VocabularyRecognizerTrainingOptions {
  std::string detectors = "D";  // DetectFeatures combination; the recognizer must use the same
  FeatureOptions features;
  VocabularyTrainingOptions tree = [] {
    VocabularyTrainingOptions o;
    o.shape = {9, 4};  // thesis 6.2.1: the selected configuration
    return o;
  }();
  VocabularyDatabaseOptions database;
  std::vector<int> model_sides_px{480, 320, 220, 150};  // sides above the image's own are skipped
  std::vector<double> model_squeezes{1.0, 0.75, 0.5};   // width factors, (0, 1]
  int min_features_per_document = 10;                   // documents with fewer features are left out
  // Background windows: random rectangles with sides in [min, max] px, at most `max_object_share`
  // of whose area lies in (padded) object boxes and with enough features; up to
  // `background_windows_per_image` per image.
  int background_windows_per_image = 6;
  int background_min_side_px = 100, background_max_side_px = 300;
  double max_object_share = 0.1;
  double object_padding_px = 8;
  uint64_t seed = 1;  // background window placement
  std::string background_label = "background";

  void Check() const;  // throws std::invalid_argument naming the field
};

struct VocabularyRecognizerTrainingReport {
  size_t model_documents = 0;
  size_t background_documents = 0;
  size_t descriptors = 0;  // training descriptors of the tree
  size_t leaves = 0;
  std::vector<std::string> untrained_labels;  // labels with no document (no features)
  double features_ms = 0, tree_ms = 0, database_ms = 0;
};

struct TrainedVocabularyRecognizer {
  std::shared_ptr<const VocabularyTree> tree;
  std::shared_ptr<VocabularyDatabase> database;  // built
  VocabularyRecognizerTrainingReport report;
};

// Throws std::invalid_argument for a bad option, an unknown detector combination or when no model
// image gives a document; robotd::Cancelled when `stop` turns true (checked between images and
// during the tree's training).
TrainedVocabularyRecognizer TrainVocabularyRecognizer(const std::vector<LabelledImage>& models,
                                                      const std::vector<BackgroundImage>& backgrounds,
                                                      const VocabularyRecognizerTrainingOptions& options,
                                                      const StopRequested& stop = {});

// The versions of a model image that become documents (exposed for tests and drawings).
std::vector<cv::Mat> ModelDocumentImages(const cv::Mat& image,
                                         const VocabularyRecognizerTrainingOptions& options);

}  // namespace robotd::perception
