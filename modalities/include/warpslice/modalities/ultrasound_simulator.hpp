#pragma once
// B-mode frames through the deformation. Two sources:
//  - an echo volume (an envelope or B-mode volume at rest, the paper's way): each pixel's rest
//    position is sampled, averaged over the elevational beam, and sent through the display chain;
//  - anatomy (CT in HU, or a label volume with a tissue table) with a speckle envelope volume
//    sampled through the same mapping, after Wein et al. (MICCAI 2007): along every scan line the
//    impedance changes reflect (amplitude coefficient r = (Z2 - Z1) / (Z2 + Z1)), each interface
//    passes 1 - r^2 of the amplitude on the round trip, and tissue attenuates it by
//    exp(-2 alpha f z) (alpha in Np, linear in frequency), so that bone and air cast acoustic
//    shadows. The received envelope is
//        e = A(z) (scatter_gain * echogenicity * speckle) + reflection_gain * A(z-) |r(z)|
//    with A the transmitted amplitude; the display chain turns it into grey.
// The elevational beam averages what the sample planes see: the echo volume; or impedance,
// attenuation and echogenicity, so that structures off the plane show where the beam is wide,
// while the speckle comes from the central plane alone (a synthetic speckle volume's point-spread
// function already holds the elevational resolution, and averaging independent speckle patterns
// would smooth it as no coherent beam does).
// The speckle moves with the tissue because every volume is sampled at the pixel's rest position.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "warpslice/core/mesh.hpp"
#include "warpslice/core/pixel_mask.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/core/volume.hpp"
#include "warpslice/modalities/display_chain.hpp"
#include "warpslice/modalities/elevational_beam.hpp"
#include "warpslice/modalities/probe.hpp"
#include "warpslice/modalities/scan_geometry.hpp"
#include "warpslice/modalities/tissue_table.hpp"

namespace warpslice {

struct AcousticSettings {
  double frequency_mhz = 3.5;     ///< centre frequency: attenuation is alpha * f
  double reflection_gain = 20.0;  ///< weight of specular reflections against speckle
  double scatter_gain = 1.0;      ///< weight of the diffuse speckle
  /// Axial length (FWHM) of the transmitted pulse: each reflection is spread along its scan line
  /// by a Gaussian of this width and peak 1, as a real echo is as long as its pulse. 0: one sample.
  double pulse_length_mm = 0.6;
};

struct UltrasoundSettings {
  ElevationalBeam beam;  ///< samples = 1: a plain slice
  DisplayChain display;
  AcousticSettings acoustic;                            ///< anatomy sources only
  Interpolation interpolation = Interpolation::Linear;  ///< of the echo, speckle and CT volumes (labels: nearest)
  /// Of the sample planes off the image plane: their values are averaged over the beam's width
  /// (millimetres), so nearest-neighbour's half-voxel position error is far below what the
  /// average smooths, at a third of trilinear's cost. Give the main interpolation for exactness.
  Interpolation off_plane_interpolation = Interpolation::Nearest;
  int scan_lines = 0;  ///< 0: ScanGeometry's default
  bool quadratic_undeforming = false;
  int threads = 0;
};

enum class AnatomyKind { Ct, Labels };

struct UltrasoundFrame {
  ImagePlane plane;
  std::vector<float> envelope;            ///< before the display chain; 0 outside the field of view
  std::vector<std::uint8_t> grey;         ///< after it; the chain's background outside
  std::vector<std::int32_t> element_ids;  ///< the central sample's (kOutsideFieldOfView outside)
  SliceStats stats;                       ///< the central sample's
  double slice_seconds = 0, acoustic_seconds = 0, display_seconds = 0;
};

class UltrasoundSimulator {
 public:
  /// From an echo volume. Keeps references to mesh and volume.
  UltrasoundSimulator(const Mesh& mesh, const Volume& echo, const Probe& probe, UltrasoundSettings settings);
  /// From anatomy and a speckle envelope volume (which may lie on another grid). A label volume's
  /// every value must be in the table (InputError naming the label otherwise).
  UltrasoundSimulator(const Mesh& mesh, const Volume& anatomy, AnatomyKind kind, const Volume& speckle,
                      TissueTable tissues, const Probe& probe, UltrasoundSettings settings);
  ~UltrasoundSimulator();
  UltrasoundSimulator(const UltrasoundSimulator&) = delete;
  UltrasoundSimulator& operator=(const UltrasoundSimulator&) = delete;

  /// One frame with the probe at `pose` (its shape and sizes fixed at construction) and the mesh
  /// at `deformed_nodes`. The returned frame is reused by the next call.
  const UltrasoundFrame& render(const ProbePose& pose, std::span<const Vec3> deformed_nodes);

  const Probe& probe() const { return m_probe; }
  /// Replaces the display chain (a live gain, TGC or dynamic-range control): only the gains per
  /// pixel are recomputed.
  void set_display(DisplayChain display);
  const DisplayChain& display() const { return m_settings.display; }
  const ScanGeometry& scan() const { return m_scan; }
  const PixelMask& field_of_view() const { return m_fov; }
  /// Every pixel's depth along its beam (mm, row-major; NaN where nothing is sampled): where the
  /// display chain's TGC is evaluated.
  std::span<const float> pixel_depths() const { return m_depth; }
  /// The sample planes' offsets along the image plane's normal (mm).
  std::span<const double> sample_offsets() const { return m_offsets; }
  /// Pixels each sample plane samples (the beam's reach at each depth).
  std::int64_t sampled_pixels(int sample) const {
    return m_sample_masks[static_cast<std::size_t>(sample)].num_pixels();
  }

 private:
  enum class Source { Echo, Ct, Labels };
  UltrasoundSimulator(const Mesh& mesh, Source source, std::vector<const Volume*> volumes, const Volume* labels,
                      TissueTable tissues, const Probe& probe, UltrasoundSettings settings);
  void accumulate_sample(int k, const SliceImage& image, const SliceImage* labels);
  void march_scan_lines();

  const Mesh& m_mesh;
  Source m_source;
  Probe m_probe;
  UltrasoundSettings m_settings;
  TissueTable m_tissues;
  ScanGeometry m_scan;
  PixelMask m_fov;             // output pixels
  PixelMask m_sampled;         // pixels sampled: the field of view, grown by one pixel for anatomy sources
  std::vector<float> m_depth;  // beam depth of every sampled pixel (NaN elsewhere)
  std::vector<float> m_line;   // and its scan-line coordinate
  std::vector<double> m_offsets;
  std::vector<PixelMask> m_sample_masks;
  std::vector<std::vector<float>> m_weights;  // per sample, per pixel
  std::vector<float> m_weight_sum;
  std::unique_ptr<Slicer> m_slicer, m_label_slicer;
  SliceImage m_image, m_label_image;
  // CT: properties per HU from kHuMin, one entry per HU; labels: per label value from m_label_min.
  std::vector<TissueProperties> m_lut;
  int m_label_min = 0;
  // Weighted sums over the samples: the echo, or impedance, attenuation and echogenicity; and
  // the central plane's speckle.
  std::vector<float> m_sum[3];
  std::vector<float> m_central_speckle;
  std::vector<float> m_gains;                     // the display chain's gains at each pixel's depth
  std::vector<float> m_transmitted, m_reflected;  // per scan line and depth sample
  // A bilinear lookup into a row-major grid, its corner and weights found once.
  struct Lookup {
    std::int32_t index = 0, step_x = 0, step_y = 0;  // corner; the next column and row (0 on the border)
    float tx = 0, ty = 0;
    /// At (x, y) clamped to a width x height grid whose columns are `column` and rows `row` apart.
    static Lookup bilinear(double x, double y, std::int64_t width, std::int64_t height, std::int64_t column,
                           std::int64_t row);
    double interpolate(const float* f) const {
      const float* a = f + index;
      const double top = a[0] + tx * (a[step_x] - a[0]);
      const double bottom = a[step_y] + tx * (a[step_y + step_x] - a[step_y]);
      return top + ty * (bottom - top);
    }
  };
  std::vector<Lookup> m_march_lookup;     // per scan-line sample: into the pixels
  std::vector<Lookup> m_scan_conversion;  // per pixel of the field of view: into the scan-line samples
  std::int64_t m_depth_samples = 0;
  UltrasoundFrame m_frame;
};

}  // namespace warpslice
