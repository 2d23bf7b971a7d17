#include "warpslice/modalities/ultrasound_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

// A 40 x 20 x 40 mm block; a 20 mm linear probe on its top, 30 mm deep, 0.5 mm pixels whose
// centres fall on the voxel centres of volumes made by `grid()`, so that nearest, linear and
// cubic sampling all read voxels exactly.
struct Block {
  Mesh mesh = testing::box_mesh(8, 4, 8, 5.0);
  Probe probe;
  Block() {
    probe.shape = LinearProbe{20.0};
    probe.depth_mm = 30.0;
    probe.spacing_mm = 0.5;
    probe.pose.centre = {20.0, 10.0, 39.75};
    probe.pose.axis = {0, 0, -1};
    probe.pose.lateral = {1, 0, 0};
  }
  static VolumeGeometry grid() {
    VolumeGeometry g;
    g.size = {81, 41, 82};
    g.spacing = {0.5, 0.5, 0.5};
    g.origin = {0.0, 0.0, -0.25};
    return g;
  }
  template <class F>
  static Volume volume(F value) {
    const VolumeGeometry g = grid();
    std::vector<float> v;
    for (std::int64_t k = 0; k < g.size[2]; ++k)
      for (std::int64_t j = 0; j < g.size[1]; ++j)
        for (std::int64_t i = 0; i < g.size[0]; ++i)
          v.push_back(static_cast<float>(value(g.world_from_index(Vec3(double(i), double(j), double(k))))));
    return Volume(g, std::move(v));
  }
  std::span<const Vec3> rest() const { return mesh.rest_nodes(); }
};

TissueProperties tissue(double z, double attenuation, double echogenicity) {
  TissueProperties t;
  t.name = "t";
  t.impedance_mrayl = z;
  t.attenuation_db_cm_mhz = attenuation;
  t.echogenicity = echogenicity;
  return t;
}

float at(const UltrasoundFrame& f, std::int64_t i, std::int64_t j) {
  return f.envelope[static_cast<std::size_t>(j * f.plane.size[0] + i)];
}

TEST(UltrasoundFromAnatomy, AnInterfacePassesOneMinusRSquaredAndAPerfectReflectorShadows) {
  const Block b;
  const Volume labels = Block::volume([](const Vec3& x) { return x.z() >= 25.0 ? 1 : 7; });
  const Volume speckle = Block::volume([](const Vec3&) { return 1.0; });
  for (double z2 : {7.8, 0.0004}) {
    TissueTable table;
    table.labels = {{1, tissue(1.63, 0.0, 1.0)}, {7, tissue(z2, 0.0, 0.5)}};
    UltrasoundSettings settings;
    settings.acoustic.pulse_length_mm = 0.0;  // the echo on one sample only
    UltrasoundSimulator sim(b.mesh, labels, AnatomyKind::Labels, speckle, table, b.probe, settings);
    const UltrasoundFrame& f = sim.render(b.probe.pose, b.rest());
    const double r = (z2 - 1.63) / (z2 + 1.63);
    // Rows 0..29 lie in label 1 (z >= 25), 30.. in label 7: the echo behind the interface is the
    // transmitted fraction of what label 7 gives alone, and the interface row adds |r|.
    for (std::int64_t i = 0; i < f.plane.size[0]; i += 5) {
      for (std::int64_t j = 0; j < 30; ++j) EXPECT_NEAR(at(f, i, j), 1.0, 1e-6) << i << ", " << j;
      EXPECT_NEAR(at(f, i, 30), (1 - r * r) * 0.5 + 20.0 * std::abs(r), 1e-5);
      for (std::int64_t j = 31; j < f.plane.size[1]; ++j) EXPECT_NEAR(at(f, i, j), (1 - r * r) * 0.5, 1e-6) << j;
    }
    if (z2 < 0.01) {
      EXPECT_LT(at(f, 20, 40), 1e-3);  // air: a shadow
    }
    // With a pulse of 1 mm (two samples) the echo spreads over the rows around the interface with
    // the pulse's Gaussian, peak |r| on the interface.
    settings.acoustic.pulse_length_mm = 1.0;
    UltrasoundSimulator pulsed(b.mesh, labels, AnatomyKind::Labels, speckle, table, b.probe, settings);
    const UltrasoundFrame& g = pulsed.render(b.probe.pose, b.rest());
    const double sigma = 1.0 / 2.3548200450309493 / 0.5;
    EXPECT_NEAR(at(g, 7, 30), (1 - r * r) * 0.5 + 20.0 * std::abs(r), 1e-5);
    EXPECT_NEAR(at(g, 7, 32), (1 - r * r) * 0.5 + 20.0 * std::abs(r) * std::exp(-2.0 / (sigma * sigma)), 1e-5);
    EXPECT_NEAR(at(g, 7, 28), 1.0 + 20.0 * std::abs(r) * std::exp(-2.0 / (sigma * sigma)), 1e-5);
  }
}

TEST(UltrasoundFromAnatomy, AttenuationInAHomogeneousMediumIsExpOfMinusTwoAlphaFZ) {
  const Block b;
  const Volume labels = Block::volume([](const Vec3&) { return 1; });
  const Volume speckle = Block::volume([](const Vec3&) { return 1.0; });
  TissueTable table;
  table.labels = {{1, tissue(1.6, 0.5, 1.0)}};
  UltrasoundSettings settings;
  settings.acoustic.frequency_mhz = 5.0;
  UltrasoundSimulator sim(b.mesh, labels, AnatomyKind::Labels, speckle, table, b.probe, settings);
  const UltrasoundFrame& f = sim.render(b.probe.pose, b.rest());
  for (std::int64_t j = 0; j < f.plane.size[1]; ++j) {
    const double z_cm = 0.05 * double(j);
    const double expected = std::exp(-2.0 * (0.5 / 8.685889638065036) * 5.0 * z_cm);
    EXPECT_NEAR(at(f, 17, j), expected, 2e-6 * expected + 1e-7) << j;
  }
}

TEST(UltrasoundFromAnatomy, BoneInCtCastsAShadowAndTheChainMakesGrey) {
  const Block b;
  const Volume ct = Block::volume([](const Vec3& x) {
    return x.z() > 20 && x.z() < 22 && x.x() < 20 ? 1500.0 : 40.0;  // a 2 mm bone plate under the left half
  });
  const Volume speckle = Block::volume([](const Vec3&) { return 1.0; });
  UltrasoundSimulator sim(b.mesh, ct, AnatomyKind::Ct, speckle, TissueTable::defaults(), b.probe, {});
  const UltrasoundFrame& f = sim.render(b.probe.pose, b.rest());
  // Row 50 is at z = 14.75, under the plate on the left (x = 15, column 10) and beside it (x = 25).
  const double shadowed = at(f, 10, 50), beside = at(f, 30, 50);
  EXPECT_GT(beside, 0.0);
  EXPECT_LT(shadowed, 0.05 * beside);
  // Above the plate both columns see the same tissue.
  EXPECT_NEAR(at(f, 10, 20), at(f, 30, 20), 1e-6);
  EXPECT_LT(f.grey[50 * f.plane.size[0] + 10], f.grey[50 * f.plane.size[0] + 30]);
}

TEST(UltrasoundFromEcho, ElevationalSamplesAreTheWeightedAverageOfSlices) {
  const Block b;
  std::mt19937_64 rng(3);
  const std::vector<Vec3> deformed = testing::smooth_deformation(b.mesh, rng, 0.4, 0.2);
  const Volume echo = testing::random_volume(Block::grid(), 11);
  UltrasoundSettings settings;
  settings.beam = {8.0, 15.0, 1.0, 5};
  settings.threads = 2;
  UltrasoundSimulator sim(b.mesh, echo, b.probe, settings);
  const UltrasoundFrame& f = sim.render(b.probe.pose, deformed);
  ASSERT_EQ(sim.sample_offsets().size(), 5u);
  // Explicit: slice each sample plane whole and average with the beam's weights.
  Slicer slicer(b.mesh, echo);
  std::vector<SliceImage> images(5);
  SliceOptions options;
  options.element_ids = true;
  const ImagePlane plane = b.probe.image_plane();
  for (std::size_t k = 0; k < 5; ++k) {
    ImagePlane p = plane;
    p.origin += sim.sample_offsets()[k] * plane.normal();
    options.interpolation = k == 0 ? Interpolation::Linear : Interpolation::Nearest;  // off-plane: nearest
    slicer.slice(p, deformed, options, images[k]);
  }
  std::int64_t compared = 0, narrow = 0;
  for (std::int64_t j = 0; j < plane.size[1]; ++j)
    for (std::int64_t i = 0; i < plane.size[0]; ++i) {
      const auto q = static_cast<std::size_t>(j * plane.size[0] + i);
      double sum = 0, weights = 0;
      for (std::size_t k = 0; k < 5; ++k) {
        const double w = settings.beam.weight(sim.sample_offsets()[k], 0.5 * double(j));
        ASSERT_GE(images[k].element_ids[q], 0);
        sum += w * images[k].intensity[q];
        weights += w;
      }
      EXPECT_NEAR(f.envelope[q], sum / weights, 1e-4) << i << ", " << j;
      ++compared;
      if (weights == 1.0) ++narrow;  // near the focus only the central plane counts
    }
  EXPECT_EQ(compared, f.plane.num_pixels());
  EXPECT_GT(narrow, 0);
  EXPECT_LT(sim.sampled_pixels(1), sim.sampled_pixels(0));  // off-plane samples only where the beam reaches
}

TEST(UltrasoundFromEcho, OnePlaneIsTheSliceThroughTheDisplayChain) {
  const Block b;
  std::mt19937_64 rng(8);
  const std::vector<Vec3> deformed = testing::smooth_deformation(b.mesh, rng, 0.4, 0.2);
  const Volume echo = testing::random_volume(Block::grid(), 2);
  UltrasoundSettings settings;
  settings.display =
      DisplayChain({TimeGainCompensation{{{0.0, 0.0}, {30.0, 12.0}}}, OverallGain{-20.0}, LogCompression{50.0}}, 9);
  UltrasoundSimulator sim(b.mesh, echo, b.probe, settings);
  const std::vector<Vec3> other = testing::smooth_deformation(b.mesh, rng, 0.5, 0.3);
  for (int repeat = 0; repeat < 3; ++repeat) {  // later frames reuse the swapped buffers
    const std::vector<Vec3>& x = repeat == 1 ? other : deformed;
    const UltrasoundFrame& f = sim.render(b.probe.pose, x);
    Slicer slicer(b.mesh, echo);
    SliceOptions options;
    const PixelMask fov = b.probe.field_of_view();
    options.field_of_view = &fov;
    options.element_ids = true;
    SliceImage image;
    slicer.slice(b.probe.image_plane(), x, options, image);
    ASSERT_EQ(f.envelope, image.intensity);
    EXPECT_EQ(f.element_ids, image.element_ids);
    for (std::int64_t j = 0; j < f.plane.size[1]; ++j)
      for (std::int64_t i = 0; i < f.plane.size[0]; ++i) {
        const auto q = static_cast<std::size_t>(j * f.plane.size[0] + i);
        EXPECT_EQ(f.grey[q], fov.contains(i, j) ? settings.display.grey(image.intensity[q], 0.5 * double(j)) : 9);
      }
  }
}

TEST(UltrasoundFromEcho, ALiveDisplayChangeRegreysTheSameEnvelope) {
  const Block b;
  const Volume echo = testing::random_volume(Block::grid(), 5);
  UltrasoundSimulator sim(b.mesh, echo, b.probe, {});
  const std::vector<float> envelope = sim.render(b.probe.pose, b.rest()).envelope;
  const DisplayChain brighter(
      {TimeGainCompensation{{{0.0, 0.0}, {30.0, 10.0}}}, OverallGain{-30.0}, LogCompression{40.0}});
  sim.set_display(brighter);
  const UltrasoundFrame& f = sim.render(b.probe.pose, b.rest());
  EXPECT_EQ(f.envelope, envelope);
  const std::int64_t j = 40, i = 20;
  const auto q = static_cast<std::size_t>(j * f.plane.size[0] + i);
  EXPECT_EQ(f.grey[q], brighter.grey(envelope[q], 0.5 * double(j)));
}

TEST(UltrasoundFromEcho, ATargetOffThePlaneShowsOnlyWhereTheBeamIsWiderThanItsOffset) {
  const Block b;
  // Aperture 10 mm, focus 20 mm deep at 1.5 mm: 10 mm wide at the face, 7 samples 1.67 mm apart.
  const ElevationalBeam beam{10.0, 20.0, 1.5, 7};
  const double offset = 10.0 / 2 * 2 / 3;  // on sample plane 2 of 3 off the centre (3.33 mm)
  // Two small bright targets 3.33 mm off the plane (+y): at 3 mm depth (beam 8.7 mm wide) and at
  // the focus.
  const auto target = [&](double depth) { return Vec3(20.0, 10.0 + offset, 39.75 - depth); };
  const Volume echo = Block::volume([&](const Vec3& x) {
    return (x - target(3.0)).cwiseAbs().maxCoeff() < 0.6 || (x - target(20.0)).cwiseAbs().maxCoeff() < 0.6 ? 100.0
                                                                                                           : 0.0;
  });
  EXPECT_GT(beam.width_at(3.0), 2 * offset);
  EXPECT_LT(beam.width_at(20.0), offset);
  const auto peak_near = [](const UltrasoundFrame& f, double depth) {
    float peak = 0;
    const std::int64_t c = f.plane.size[0] / 2, row = std::lround(depth / 0.5);
    for (std::int64_t j = row - 3; j <= row + 3; ++j)
      for (std::int64_t i = c - 3; i <= c + 3; ++i) peak = std::max(peak, at(f, i, j));
    return peak;
  };
  UltrasoundSettings thick;
  thick.beam = beam;
  UltrasoundSimulator with_beam(b.mesh, echo, b.probe, thick);
  const UltrasoundFrame& f = with_beam.render(b.probe.pose, b.rest());
  EXPECT_GT(peak_near(f, 3.0), 10.0);  // the shallow target shows
  EXPECT_EQ(peak_near(f, 20.0), 0.0);  // the one at the focus does not
  UltrasoundSimulator plain(b.mesh, echo, b.probe, {});
  const UltrasoundFrame& g = plain.render(b.probe.pose, b.rest());
  EXPECT_EQ(peak_near(g, 3.0), 0.0);  // a plain slice misses both
  EXPECT_EQ(peak_near(g, 20.0), 0.0);
}

TEST(Ultrasound, ARigidMotionOfTissueAndProbeTogetherLeavesTheImageUnchanged) {
  const Block b;
  std::mt19937_64 rng(5);
  const std::vector<Vec3> deformed = testing::smooth_deformation(b.mesh, rng, 0.3, 0.2);
  const Volume ct =
      Block::volume([](const Vec3& x) { return 40.0 + 600.0 * std::sin(0.3 * x.x()) * std::cos(0.2 * x.z()); });
  const Volume speckle = testing::random_volume(Block::grid(), 4);
  UltrasoundSettings settings;
  settings.beam = {6.0, 15.0, 2.0, 5};
  UltrasoundSimulator sim(b.mesh, ct, AnatomyKind::Ct, speckle, TissueTable::defaults(), b.probe, settings);
  const std::vector<float> before = sim.render(b.probe.pose, deformed).envelope;
  const Mat3 rotation = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 shift(12.0, -40.0, 7.5);
  std::vector<Vec3> moved;
  for (const Vec3& x : deformed) moved.push_back(rotation * x + shift);
  ProbePose pose = b.probe.pose;
  pose.centre = rotation * pose.centre + shift;
  pose.axis = rotation * pose.axis;
  pose.lateral = rotation * pose.lateral;
  const std::vector<float> after = sim.render(pose, moved).envelope;
  const auto [lo, hi] = std::minmax_element(before.begin(), before.end());
  double worst = 0;
  for (std::size_t p = 0; p < before.size(); ++p) worst = std::max(worst, double(std::abs(after[p] - before[p])));
  EXPECT_GT(*hi - *lo, 0.1f);
  EXPECT_LE(worst, 1e-6 * (*hi - *lo));
}

TEST(Ultrasound, RejectsLabelsTheTableLacksAndBadSettings) {
  const Block b;
  const Volume labels = Block::volume([](const Vec3& x) { return x.z() > 30 ? 1 : 5; });
  const Volume speckle = Block::volume([](const Vec3&) { return 1.0; });
  try {
    UltrasoundSimulator(b.mesh, labels, AnatomyKind::Labels, speckle, TissueTable::defaults(), b.probe, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("label 5 has no tissue"), std::string::npos) << e.what();
  }
  UltrasoundSettings s;
  s.beam.samples = 4;
  EXPECT_THROW(UltrasoundSimulator(b.mesh, speckle, b.probe, s), InputError);
  s = {};
  s.acoustic.frequency_mhz = 0;
  EXPECT_THROW(UltrasoundSimulator(b.mesh, speckle, AnatomyKind::Ct, speckle, TissueTable::defaults(), b.probe, s),
               InputError);
}

}  // namespace
}  // namespace warpslice
