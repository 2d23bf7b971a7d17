// The probe demo's session without a window: the hand's controls mapped onto poses, the face
// kept on a curved surface, the recorded path replayed bit for bit, the overlays, the frame
// worker that keeps the window responsive, and headless frames equal to `warpslice run`.
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "frame_worker.hpp"
#include "headless_run.hpp"
#include "image_overlays.hpp"
#include "io_test_support.hpp"
#include "live_renderer.hpp"
#include "path_recorder.hpp"
#include "probe_controller.hpp"
#include "scripted_path.hpp"
#include "surface_follower.hpp"
#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/metaimage.hpp"

namespace warpslice::probe_demo {
namespace {

constexpr double kHeight = 6.0;
// The top of a 12 x 6 x 6 mm box raised by a bump along x: a curved body to slide over.
double bump(double x) { return 2.0 * std::sin(M_PI * x / 12.0); }

Mesh curved_block() {
  const Mesh box = testing::box_mesh(12, 6, 6, 1.0);
  std::vector<Vec3> nodes(box.rest_nodes().begin(), box.rest_nodes().end());
  for (Vec3& x : nodes) x.z() *= (kHeight + bump(x.x())) / kHeight;
  return Mesh(std::move(nodes), box.element_type(), {box.connectivity().begin(), box.connectivity().end()},
              "curved block");
}

ProbePose looking_down(const Vec3& centre) {
  ProbePose p;
  p.centre = centre;
  p.axis = {0, 0, -1};
  p.lateral = {1, 0, 0};
  return p;
}

bool same_pose(const ProbePose& a, const ProbePose& b) {
  return a.centre == b.centre && a.axis == b.axis && a.lateral == b.lateral;
}

TEST(SurfaceFollower, FindsWhereALineEntersTheBody) {
  const Mesh mesh = curved_block();
  const SurfaceFollower surface(mesh);
  // Above the node at x = 3: the top lies at 6 + bump(3).
  const auto down = surface.entry_distance({3, 2, 20}, {0, 0, -1});
  ASSERT_TRUE(down);
  EXPECT_NEAR(*down, 20 - (kHeight + bump(3)), 1e-12);
  // From below it enters through the bottom; beside the body it misses.
  EXPECT_NEAR(*surface.entry_distance({3, 2, -5}, {0, 0, 1}), 5.0, 1e-12);
  EXPECT_FALSE(surface.entry_distance({30, 2, 20}, {0, 0, -1}));
  // Through an edge shared by two triangles the line is not lost between them.
  EXPECT_TRUE(surface.entry_distance({3.5, 2.5, 20}, {0, 0, -1}));
}

TEST(ProbeController, SlidesOverACurvedSurfaceKeepingItsIndentation) {
  const Mesh mesh = curved_block();
  const SurfaceFollower surface(mesh);
  // Start 0.5 mm into the tissue above node (2, 3).
  ProbeController hand(looking_down({2, 3, kHeight + bump(2) - 0.5}), &surface);
  EXPECT_NEAR(hand.indentation_mm(), 0.5, 1e-12);
  EXPECT_TRUE(hand.over_surface());
  ProbeInput right;
  right.slide_lateral = 1;
  for (int k = 1; k <= 8; ++k) {
    EXPECT_TRUE(hand.apply(right, 1.0 / 15.0));  // 1 mm a step at 15 mm/s
    const double x = 2.0 + k;
    EXPECT_NEAR(hand.pose().centre.x(), x, 1e-9);
    EXPECT_NEAR(hand.pose().centre.z(), kHeight + bump(x) - 0.5, 1e-9) << "at x = " << x;
    EXPECT_NEAR(hand.pose().centre.y(), 3.0, 1e-12);
  }
  // Pressing in moves the face along the beam by the rate times the time.
  ProbeInput press;
  press.press = 1;
  const Vec3 before = hand.pose().centre;
  hand.apply(press, 0.2);  // 5 mm/s
  EXPECT_NEAR(hand.indentation_mm(), 1.5, 1e-9);
  EXPECT_NEAR((hand.pose().centre - before).dot(Vec3(0, 0, -1)), 1.0, 1e-9);
  // Fine control is slower; lifting off goes negative and is clamped.
  press.press = -1;
  press.fine = true;
  hand.apply(press, 1.0);
  EXPECT_NEAR(hand.indentation_mm(), 0.5, 1e-9);
  press.fine = false;
  hand.apply(press, 100.0);
  EXPECT_EQ(hand.indentation_mm(), -ProbeController::kMaxLift);
  // Off the side of the body the probe moves freely and says so.
  ProbeInput far;
  far.slide_lateral = 1;
  hand.apply(far, 2.0);
  EXPECT_FALSE(hand.over_surface());
  hand.reset();
  EXPECT_TRUE(hand.over_surface());
  EXPECT_NEAR(hand.indentation_mm(), 0.5, 1e-12);
}

TEST(ProbeController, KeepsToThePartOfABodyItIsOnWhereTheBeamCrossesTwo) {
  // A C-shaped block: a slot 2 mm high (z in [2, 4)) cut in from x = 2, so a probe in the slot,
  // on the lower arm, has the upper arm above it along its beam.
  const Mesh mesh = testing::box_mesh_if(8, 4, 6, 1.0, Vec3::Zero(), 0.0, 1,
                                         [](int i, int, int k) { return !(k >= 2 && k < 4 && i >= 2); });
  const SurfaceFollower surface(mesh);
  ProbeController hand(looking_down({6, 2, 1.5}), &surface);  // 0.5 mm into the lower arm
  EXPECT_NEAR(hand.indentation_mm(), 0.5, 1e-12);
  ProbeInput left;
  left.slide_lateral = -1;
  for (int k = 1; k <= 3; ++k) {
    hand.apply(left, 1.0 / 15.0);
    EXPECT_NEAR(hand.pose().centre.z(), 1.5, 1e-9) << "still on the lower arm at x = " << hand.pose().centre.x();
  }
}

TEST(ProbeController, TurnsKeepTheFrameOrthonormalAndTheFaceOnTheSurface) {
  const Mesh mesh = curved_block();
  const SurfaceFollower surface(mesh);
  ProbeController hand(looking_down({6, 3, kHeight + bump(6) - 1.0}), &surface);
  ProbeInput turn;
  turn.rotate = 1;
  hand.apply(turn, 1.0);  // 0.5 rad about the beam
  EXPECT_NEAR(hand.pose().lateral.dot(Vec3(1, 0, 0)), std::cos(0.5), 1e-12);
  EXPECT_NEAR(hand.pose().lateral.dot(Vec3(0, 1, 0)), -std::sin(0.5), 1e-12);  // right-handed about -z
  ProbeInput tilt;
  tilt.tilt = 1;
  tilt.rock = -0.5;
  for (int k = 0; k < 20; ++k) hand.apply(tilt, 0.03);
  const ProbePose& p = hand.pose();
  EXPECT_NEAR(p.axis.norm(), 1.0, 1e-15);
  EXPECT_NEAR(p.lateral.norm(), 1.0, 1e-15);
  EXPECT_NEAR(p.axis.dot(p.lateral), 0.0, 1e-15);
  EXPECT_GT(std::acos(-p.axis.z()), 0.25);  // tilted from the vertical
  // The face is 1 mm past the surface along its own, tilted, beam.
  const auto entry = surface.entry_distance(p.centre - 100.0 * p.axis, p.axis);
  ASSERT_TRUE(entry);
  EXPECT_NEAR(100.0 - *entry, 1.0, 1e-9);
  EXPECT_NEAR(hand.indentation_mm(), 1.0, 1e-12);
}

TEST(ProbeController, TheImageFollowsTheMouseAndBadInputIsIgnored) {
  ProbeController hand(looking_down({0, 0, 0}), nullptr);  // no body: a free probe
  EXPECT_TRUE(hand.drag_image(2.0, 0.5));                  // drag right 2 mm, up 0.5 mm
  EXPECT_NEAR(hand.pose().centre.x(), -2.0, 1e-12);        // the probe slides left: the tissue moves right
  EXPECT_NEAR(hand.pose().centre.z(), -0.5, 1e-12);        // and presses in along the beam
  const ProbePose before = hand.pose();
  ProbeInput bad;
  bad.slide_lateral = std::nan("");
  bad.press = 1e300;  // clamped to full speed
  hand.apply(bad, 0.1);
  EXPECT_NEAR((hand.pose().centre - before.centre).norm(), 0.5, 1e-12);
  EXPECT_FALSE(hand.apply(ProbeInput{}, 0.1));
  EXPECT_FALSE(hand.apply(bad, -1.0));
  EXPECT_FALSE(hand.apply(bad, std::nan("")));
  EXPECT_FALSE(hand.drag_image(std::nan(""), 1.0));
}

TEST(PathRecorder, ARecordedPathReadsBackToTheSamePoses) {
  const Mesh mesh = curved_block();
  const SurfaceFollower surface(mesh);
  ProbeController hand(looking_down({3, 3, kHeight + bump(3)}), &surface);
  const std::vector<TimedPose> path = scripted_path(hand, 40, 30.0);
  ASSERT_EQ(path.size(), 40u);
  PathRecorder recorder;
  for (const TimedPose& p : path) EXPECT_TRUE(recorder.add(p.time_s, p.pose));
  EXPECT_FALSE(recorder.add(path.back().time_s, path.back().pose)) << "times must increase";
  const auto dir = testing::scratch_dir("probe_recorder");
  recorder.write_csv(dir / "path.csv");
  // What `warpslice run --trajectory path.csv --fps 30` images: the trajectory at its frame times.
  const ProbeTrajectory replay = read_tracked_poses_csv(dir / "path.csv");
  const std::vector<double> times = replay.frame_times(30.0);
  ASSERT_EQ(times.size(), path.size());
  for (std::size_t k = 0; k < path.size(); ++k) {
    EXPECT_EQ(times[k], path[k].time_s);
    // To the last bits only: the quaternion round trip rounds. The frames a replay images are
    // therefore drawn from the read-back path (replayed_path), which is that replay bit for bit.
    const ProbePose r = replay.at(times[k]);
    EXPECT_LT((r.centre - path[k].pose.centre).norm(), 1e-12) << "frame " << k;
    EXPECT_LT((r.axis - path[k].pose.axis).norm(), 1e-15) << "frame " << k;
    EXPECT_LT((r.lateral - path[k].pose.lateral).norm(), 1e-15) << "frame " << k;
    EXPECT_TRUE(same_pose(replayed_path(path).at(times[k]), r)) << "frame " << k;
  }
  // The path did something: pressed, slid, turned.
  EXPECT_GT((path.back().pose.centre - path.front().pose.centre).norm(), 2.0);
  EXPECT_LT(path.back().pose.lateral.dot(path.front().pose.lateral), 0.999);
  // A slower tracker rate keeps fewer poses; an empty recording is an error naming the file.
  PathRecorder slow(0.099);
  for (const TimedPose& p : path) slow.add(p.time_s, p.pose);
  EXPECT_EQ(slow.size(), 14u);  // every third: 0, 0.1, ..., 1.3 s
  EXPECT_THROW(PathRecorder().write_csv(dir / "empty.csv"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "empty.csv"));
}

TEST(ImageOverlays, TintEdgesAndInvertedElements) {
  // 4 x 2 pixels: elements 7 7 8 8 / 7 -1 8 8.
  const std::vector<std::uint8_t> grey = {10, 20, 30, 40, 50, 60, 70, 80};
  const std::vector<std::int32_t> ids = {7, 7, 8, 8, 7, -1, 8, 8};
  Overlays none;
  none.inverted = false;
  const auto plain = compose_rgba(4, 2, grey, ids, {}, none);
  for (std::size_t p = 0; p < grey.size(); ++p) {
    EXPECT_EQ(plain[4 * p], grey[p]);
    EXPECT_EQ(plain[4 * p + 1], grey[p]);
    EXPECT_EQ(plain[4 * p + 3], 255);
  }
  Overlays edges;
  edges.mesh_edges = true;
  const auto e = compose_rgba(4, 2, grey, ids, {}, edges);
  EXPECT_EQ(e[4 * 1 + 2], 60) << "pixel (1, 0) borders element 8: an edge";
  EXPECT_EQ(e[4 * 0 + 2], 10) << "pixel (0, 0) has element 7 right and below: no edge";
  const std::vector<std::int32_t> inverted = {8};
  const auto r = compose_rgba(4, 2, grey, ids, inverted, Overlays{});
  EXPECT_GT(r[4 * 3], r[4 * 3 + 1]) << "element 8 shows red";
  EXPECT_EQ(r[4 * 0], 10) << "element 7 stays grey";
  // Without ids there is nothing to tint.
  EXPECT_EQ(compose_rgba(4, 2, grey, {}, inverted, edges), plain);
}

// The CLI, as in cli_test.
int run_cli(const std::string& arguments, std::string& output) {
  const std::string command = std::string(WARPSLICE_CLI) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Headless, FramesEqualWarpsliceRunOnTheRecordedPath) {
  const auto dir = testing::scratch_dir("probe_headless");
  // The built-in scene with its corotational model: each frame's Newton starts from the last, so
  // equal frames also mean the same history.
  std::filesystem::path scene_file = dir / "probe_scene.json";
  std::ofstream(scene_file) << default_probe_scene_json();
  HeadlessOptions options;
  options.frames = 16;
  options.fps = 30;
  options.out = dir / "headless";
  const HeadlessSummary s = run_headless(read_scene_file(scene_file), options);
  ASSERT_EQ(s.frames, 16u);
  EXPECT_GT(s.medians.total, 0.0);
  std::string output;
  ASSERT_EQ(run_cli(fmt::format("run {} --trajectory {} --fps 30 --reach mesh --out {}", scene_file.string(),
                                s.path_csv.string(), (dir / "run").string()),
                    output),
            0)
      << output;
  for (int k = 0; k < 16; ++k) {
    const std::string name = fmt::format("frame_{:04d}.png", k);
    const std::string a = file_bytes(options.out / name), b = file_bytes(dir / "run" / name);
    ASSERT_FALSE(a.empty()) << name;
    EXPECT_TRUE(a == b) << name << " differs between warpslice-probe --headless and warpslice run";
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "run" / "frame_0016.png"));
  // And the frames do change along the path (the probe presses and slides).
  EXPECT_NE(file_bytes(options.out / "frame_0000.png"), file_bytes(options.out / "frame_0015.png"));
}

TEST(FrameWorker, RendersOffThreadKeepsTheLastGoodFrameAndReportsFailures) {
  Scene scene = default_probe_scene();
  scene.model = "condensed-linear";
  scene.reach = ProbeReach::Mesh;
  FrameWorker worker(scene);
  worker.wait_idle();
  ASSERT_FALSE(worker.failed()) << worker.status();
  const LiveSettings settings = *worker.initial_settings();
  ProbePose pose = *worker.start_pose();
  pose.centre.z() -= 2.0;  // pressed 2 mm in
  const std::uint64_t first = worker.request(pose, settings);
  worker.wait_idle();
  std::optional<LiveFrame> frame = worker.take();
  ASSERT_TRUE(frame) << worker.status();
  EXPECT_EQ(frame->sequence, first);
  EXPECT_GT(frame->contact_nodes, 0u);
  EXPECT_FALSE(worker.take()) << "a frame is taken once";
  // The same frame as the renderer gives without a thread.
  LiveRenderer direct(scene);
  EXPECT_EQ(direct.render(pose, settings).grey, frame->grey);
  // A probe the simulator refuses: a message, and the frame made with the last good probe.
  LiveSettings bad = settings;
  bad.probe.depth_mm = -5;
  ++bad.probe_version;
  worker.request(pose, bad);
  worker.wait_idle();
  frame = worker.take();
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->grey, direct.render(pose, settings).grey);
  EXPECT_NE(worker.status().find("depth"), std::string::npos) << worker.status();
  // Many requests at once: the newest wins, older ones waiting are dropped.
  std::uint64_t last = 0;
  for (int k = 0; k < 10; ++k) {
    pose.centre.x() += 0.2;
    last = worker.request(pose, settings);
  }
  worker.wait_idle();
  frame = worker.take();
  ASSERT_TRUE(frame) << worker.status();
  EXPECT_EQ(frame->sequence, last);
  EXPECT_EQ(worker.status(), "");
  // Every model switches live; the volume slice shows the echo volume through the deformation.
  for (const char* model : {"none", "linear", "corotational", "mass-spring", "condensed-linear"}) {
    LiveSettings s = settings;
    s.model = model;
    worker.request(pose, s);
    worker.wait_idle();
    frame = worker.take();
    ASSERT_TRUE(frame) << model << ": " << worker.status();
    EXPECT_EQ(frame->model, model);
    EXPECT_EQ(frame->contact_nodes > 0, std::string(model) != "none") << model;
  }
  LiveSettings slice = settings;
  slice.modality = Modality::VolumeSlice;
  worker.request(pose, slice);
  worker.wait_idle();
  frame = worker.take();
  ASSERT_TRUE(frame) << worker.status();
  EXPECT_EQ(frame->grey.size(), static_cast<std::size_t>(frame->width * frame->height));
  EXPECT_GT(frame->stats.pixels_inside, 0);
}

TEST(LiveRenderer, AnMrSceneIsSlicedWithItsWindowAndMakesNoUltrasound) {
  // A 20 mm cube of linear tets over an MR-like volume whose value is 10 x (mm): at rest the
  // slice's pixel at x mm shows 10 x through the window.
  const auto dir = testing::scratch_dir("probe_mr");
  write_mesh_file(dir / "box.vtu", to_unstructured_grid(testing::box_mesh(4, 4, 4, 5.0)));
  VolumeGeometry g;
  g.size = {41, 41, 41};
  g.spacing = Vec3::Constant(0.5);
  std::vector<float> values(static_cast<std::size_t>(g.num_voxels()));
  for (std::size_t n = 0; n < values.size(); ++n) values[n] = 5.0f * static_cast<float>(n % 41);  // 10 per mm along x
  write_metaimage(dir / "mr.mha", Volume(g, values));
  std::ofstream(dir / "scene.json") << R"({"mesh": "box.vtu", "source": {"mr": "mr.mha"},
    "probe": {"type": "linear", "width_mm": 16, "depth_mm": 16, "spacing_mm": 0.5},
    "trajectory": {"keys": [{"t": 0, "centre": [10, 10, 20], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]}})";
  Scene scene = read_scene_file(dir / "scene.json");
  EXPECT_EQ(scene.source, SceneSource::Mr);
  LiveRenderer renderer(scene);
  LiveSettings settings = renderer.initial_settings();
  EXPECT_EQ(settings.modality, Modality::VolumeSlice);
  EXPECT_EQ(renderer.volume_name(), "MR");
  settings.window = {200.0, 100.0};  // 0 .. 200 onto black .. white
  const LiveFrame f = renderer.render(renderer.start_pose(), settings);
  ASSERT_EQ(f.width, 33);
  for (int i = 0; i < f.width; i += 8) {
    const double x = 10.0 + (i - 16) * 0.5;  // the column's position, mm
    const double expected = std::clamp(10.0 * x * 255.0 / 200.0, 0.0, 255.0);
    EXPECT_NEAR(f.grey[static_cast<std::size_t>(10 * f.width + i)], expected, 0.51) << "column " << i;
  }
  settings.modality = Modality::Ultrasound;
  try {
    renderer.render(renderer.start_pose(), settings);
    ADD_FAILURE() << "an MR scene made ultrasound";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no ultrasound"), std::string::npos) << e.what();
  }
  // A model the scene cannot build (a mesh file without a setup): a warning, and the frame
  // made as before.
  settings.modality = Modality::VolumeSlice;
  settings.model = "linear";
  const LiveFrame unbuilt = renderer.render(renderer.start_pose(), settings);
  EXPECT_NE(unbuilt.warning.find("setup"), std::string::npos) << unbuilt.warning;
  EXPECT_EQ(unbuilt.grey, f.grey);
  EXPECT_EQ(unbuilt.model, "none");
  // warpslice run refuses it, naming the file.
  std::string output;
  EXPECT_EQ(run_cli("run " + (dir / "scene.json").string() + " --out " + (dir / "frames").string(), output), 1);
  EXPECT_NE(output.find("scene.json: an mr source makes no ultrasound"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "frames" / "frame_0000.png"));
}

TEST(FrameWorker, ABadSceneIsAnErrorNamingTheFile) {
  Scene scene = default_probe_scene();
  scene.mesh = "/nonexistent/tissue.vtu";
  FrameWorker worker(scene);
  worker.wait_idle();
  EXPECT_TRUE(worker.failed());
  EXPECT_NE(worker.status().find("/nonexistent/tissue.vtu"), std::string::npos) << worker.status();
}

}  // namespace
}  // namespace warpslice::probe_demo
