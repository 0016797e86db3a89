#pragma once
// Knobs of the detectors and the descriptor, with the defaults of the thesis and of the original
// papers it follows (ch. 2.4). Pixel values are on the 0..255 scale for OpenCV detectors and on
// the 0..1 scale for the VLFeat covariant detectors, which is what their thresholds refer to.
namespace robotd::perception {

// DoG via OpenCV SIFT (Lowe 2004). OpenCV always doubles the image it is given (first octave -1,
// Lowe 2004 sec. 3.3) and has no switch to turn that off; `first_octave_scale` < 2 therefore
// hands it a smoothed, reduced copy of the image so that its doubled octave lands at that scale,
// and maps the keypoints back (docs/features.md, "DoG speed").
struct DogOptions {
  int octave_layers = 3;             // scales sampled per octave; Lowe 2004 sec. 3.2
  double contrast_threshold = 0.04;  // |D| threshold (OpenCV scaling of Lowe's 0.03); low-contrast rejection
  double edge_threshold = 10;        // principal curvature ratio r; Lowe 2004 sec. 4.1
  double sigma = 1.6;                // base smoothing, pixels; Lowe 2004 sec. 3.3
  // Sampling of the first octave relative to the input image, in [1, 2]: 2 = doubled image
  // (first octave -1, Lowe 2004 sec. 3.3, OpenCV's only mode; the default, which object databases
  // and vocabulary trees were built with), 1 = the image's own resolution (first octave 0: no
  // regions below sigma ~1.6 px, ~1/4 of the pyramid work; issue 15 measured 3.9x less CPU at
  // recall within 0.01 for the SIFT recognizer, docs/features.md "DoG speed").
  double first_octave_scale = 2.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

// MSER via OpenCV (Matas et al 2002), on both polarities (MSER+ and MSER-), thesis 2.4.1.
struct MserOptions {
  int delta = 5;                   // grey-level step over which stability is measured; Matas 2002
  int min_area_px = 60;            // smallest region, pixels (OpenCV default)
  double max_area_fraction = 0.1;  // largest region as a fraction of the image area
  double max_variation = 0.25;     // maximal relative area change over delta (OpenCV default)
  double min_diversity = 0.2;      // prunes nested regions of almost equal size (OpenCV default)
  // Measurement region = the region's second-moment ellipse scaled by this factor; thesis 2.4.1
  // (Matas 2002 use 1.5, 2 and 3 times the region; we take the most distinctive, 3).
  double measurement_region_scale = 3.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

// Harris-/Hessian-Laplace and -Affine via VLFeat covdet (Mikolajczyk & Schmid 2004). Affine
// adaptation (thesis 2.4.1 steps 1-7) uses VLFeat's fixed iteration limit and isotropy test.
struct CovariantOptions {
  // 0 starts at the image resolution, as Mikolajczyk & Schmid's detectors used in the thesis do;
  // -1 doubles the image first (Lowe-style upscaling): more small regions at about 4x the time.
  int first_octave = 0;
  int num_octaves = -1;  // -1 = as many as the image size allows
  // Scales per octave; VLFeat default (xi = 2^(1/3) ~ 1.26; thesis 2.4.1 quotes 1.2-1.4).
  int octave_resolution = 3;
  double base_scale = 1.6;                 // sigma of the first level, pixels
  double harris_peak_threshold = 2e-6;     // scale-normalized Harris response, 0..1 images (VLFeat default)
  double hessian_peak_threshold = 0.003;   // scale-normalized det(Hessian), 0..1 images (VLFeat default)
  double edge_threshold = 10;              // rejects edge-like peaks (curvature ratio), as Lowe 2004
  double laplacian_peak_threshold = 0.01;  // LoG response needed at the characteristic scale, eq. 2.7
  int max_orientations = 4;                // dominant orientations kept per region (each becomes a feature)
  double boundary_margin_px = 2;           // drops regions whose centre is this close to the border

  void Check() const;  // throws std::invalid_argument naming the field
};

// SIFT descriptor computed on each region's normalized patch (thesis 2.4.2).
struct DescriptorOptions {
  int patch_resolution = 15;  // normalized patch is (2r+1)^2 pixels
  // Patch half-width in frame units: 4 cells of 3 sigma plus one cell of margin (Lowe 2004).
  double patch_extent = 7.5;
  double patch_smoothing = 1.0;  // anti-aliasing of the warp, in patch pixels
  float clip_threshold = 0.2f;   // Lowe 2004 / thesis 2.4.2: clip unit vector at 0.2 and renormalize

  void Check() const;  // throws std::invalid_argument naming the field
};

struct FeatureOptions {
  DogOptions dog;
  MserOptions mser;
  CovariantOptions covariant;
  DescriptorOptions descriptor;
  // Cap per detector kind, strongest |response| first; 0 keeps all (the thesis sets no cap).
  int max_features_per_detector = 0;

  void Check() const;  // throws std::invalid_argument naming the first out-of-range field
};

}  // namespace robotd::perception
