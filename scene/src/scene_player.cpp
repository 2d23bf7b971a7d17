#include "warpslice/scene/scene_player.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/volume_file.hpp"
#include "warpslice/modalities/speckle_volume.hpp"
#include "warpslice/models/model_factory.hpp"
#include "warpslice/models/probe_contact.hpp"
#include "warpslice/models/setup_file.hpp"
#include "warpslice/scene/demo_phantom.hpp"

namespace warpslice {
namespace {

constexpr double kSpeckleMargin = 10.0;  // mm beyond what the probe images, for the deformation
constexpr std::int64_t kMaxSpeckleVoxels = 200'000'000;

struct Box {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  void add(const Vec3& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
};

Box world_bounds(const VolumeGeometry& g) {
  Box b;
  for (int c = 0; c < 8; ++c)
    b.add(g.world_from_index(Vec3(c & 1 ? double(g.size[0] - 1) : 0.0, c & 2 ? double(g.size[1] - 1) : 0.0,
                                  c & 4 ? double(g.size[2] - 1) : 0.0)));
  return b;
}

}  // namespace

ScenePlayer::~ScenePlayer() = default;

ScenePlayer::ScenePlayer(const Scene& scene, std::function<void(const std::string&, double)> progress,
                         std::function<void(const std::string&)> notice)
    : m_scene(scene), m_notice(std::move(notice)) {
  const std::string name = scene.file.string();
  const auto say = [&](const std::string& line) {
    if (m_notice) m_notice(line);
  };
  const auto report = [&](const std::string& label) {
    return [&progress, label](double f) {
      if (progress) progress(label, f);
    };
  };
  const demo::PhantomGeometry phantom;
  if (scene.mesh) {
    m_grid = read_mesh_file(*scene.mesh);
    m_mesh = std::make_unique<Mesh>(Mesh::from_grid(m_grid, scene.mesh->string()));
  } else {
    say("meshing the demo phantom with TetGen");
    m_mesh = std::make_unique<Mesh>(demo::phantom_mesh(phantom, scene.phantom_max_volume));
    m_grid = to_unstructured_grid(*m_mesh);
  }
  say(fmt::format("mesh: {} nodes, {} {}", m_mesh->num_nodes(), m_mesh->num_elements(), describe_elements(*m_mesh)));
  m_deformed.assign(m_mesh->rest_nodes().begin(), m_mesh->rest_nodes().end());

  // Every frame's pose is checked before any work: a plane that misses the rest mesh is an error.
  m_times = scene.trajectory.frame_times(scene.fps);
  {
    Probe probe = scene.probe;
    VolumeGeometry unit;
    unit.size = {1, 1, 1};
    const Volume dummy(unit, std::vector<float>(1, 0.0f));
    Slicer slicer(*m_mesh, dummy);
    SliceOptions options;
    options.interpolation = Interpolation::Nearest;
    SliceImage image;
    const PixelMask field_of_view = probe.field_of_view();  // the shape is fixed: only the pose moves
    options.field_of_view = &field_of_view;
    for (std::size_t k = 0; k < m_times.size(); ++k) {
      probe.pose = scene.trajectory.at(m_times[k]);
      probe.validate(fmt::format("{}: trajectory frame {} (t = {} s)", name, k, m_times[k]));
      if (slicer.slice(probe.image_plane(), m_mesh->rest_nodes(), options, image).pixels_inside == 0)
        throw InputError(
            fmt::format("{}: trajectory frame {} (t = {} s): the probe at ({:.4g}, {:.4g}, {:.4g}) looking "
                        "along ({:.3g}, {:.3g}, {:.3g}) images no part of the mesh",
                        name, k, m_times[k], probe.pose.centre.x(), probe.pose.centre.y(), probe.pose.centre.z(),
                        probe.pose.axis.x(), probe.pose.axis.y(), probe.pose.axis.z()));
    }
  }

  // Volumes.
  UltrasoundSettings settings = scene.ultrasound;
  if (scene.source == SceneSource::DemoPhantom) {
    m_volume = demo::phantom_envelope_volume(phantom, scene.speckle_spacing_mm,
                                             report("synthesizing the phantom's speckle"), scene.speckle_seed);
  } else if (scene.source == SceneSource::Echo || scene.source == SceneSource::Mr) {
    m_volume = read_volume(scene.volume);
  } else {
    m_volume = read_volume(scene.volume);
    const bool ct = scene.source == SceneSource::Ct;
    if (scene.speckle) {
      m_speckle = read_volume(*scene.speckle);
    } else {
      // Speckle where the probe looks: every frame's image rectangle, as thick as the beam,
      // with a margin for the tissue's motion, inside the anatomy volume.
      Probe probe = scene.probe;
      const double half_thickness = settings.beam.samples > 1 ? settings.beam.offsets(probe.depth_mm).back() : 0.0;
      Box imaged;
      if (scene.reach == ProbeReach::Mesh) {  // anywhere on the mesh: all of it
        for (const Vec3& x : m_mesh->rest_nodes()) imaged.add(x);
      } else {
        for (double t : m_times) {
          probe.pose = scene.trajectory.at(t);
          const ImagePlane plane = probe.image_plane();
          const Vec3 normal = plane.normal();
          for (int c = 0; c < 4; ++c) {
            const Vec3 corner = plane.origin + (c & 1 ? double(plane.size[0] - 1) * plane.spacing[0] : 0.0) * plane.u +
                                (c & 2 ? double(plane.size[1] - 1) * plane.spacing[1] : 0.0) * plane.v;
            imaged.add(corner + (half_thickness + kSpeckleMargin) * normal);
            imaged.add(corner - (half_thickness + kSpeckleMargin) * normal);
          }
        }
      }
      const Box anatomy = world_bounds(m_volume.geometry());
      const Vec3 lo = (imaged.lo - Vec3::Constant(kSpeckleMargin)).cwiseMax(anatomy.lo);
      const Vec3 hi = (imaged.hi + Vec3::Constant(kSpeckleMargin)).cwiseMin(anatomy.hi);
      if (!(lo.array() < hi.array()).all())
        throw InputError(fmt::format("{}: the probe's images lie outside the {} volume {}", name, ct ? "CT" : "label",
                                     scene.volume.string()));
      SpeckleVolumeOptions o;
      o.geometry.origin = lo;
      o.geometry.spacing = Vec3::Constant(scene.speckle_spacing_mm);
      for (int a = 0; a < 3; ++a)
        o.geometry.size[a] = static_cast<std::int64_t>(std::ceil((hi[a] - lo[a]) / scene.speckle_spacing_mm)) + 1;
      if (o.geometry.num_voxels() > kMaxSpeckleVoxels)
        throw InputError(
            fmt::format("{}: source.speckle: {} x {} x {} voxels at {} mm is too many (limit {}); give a "
                        "coarser spacing_mm",
                        name, o.geometry.size[0], o.geometry.size[1], o.geometry.size[2], scene.speckle_spacing_mm,
                        kMaxSpeckleVoxels));
      o.seed = scene.speckle_seed;
      // The tissue's echogenicity multiplies the speckle per frame; its scatterer density shapes it here.
      const TissueTable& tissues = scene.tissues;
      const Volume& anatomy_volume = m_volume;
      o.scatterer_density = [&](const Vec3& x) {
        const float v = anatomy_volume.nearest_value(x);
        if (ct) return tissues.at_hu(v).scatterer_density;
        const auto it = tissues.labels.find(static_cast<int>(std::lround(v)));
        return it == tissues.labels.end() ? 1.0 : it->second.scatterer_density;
      };
      o.psf_sigma = {0.35, 0.8, 0.35};
      o.progress = report(fmt::format("synthesizing speckle ({} x {} x {} voxels)", o.geometry.size[0],
                                      o.geometry.size[1], o.geometry.size[2]));
      m_speckle = make_speckle_envelope(o);
    }
  }
  build_simulator(scene.probe, settings);

  // The model.
  if (!scene.setup_text.empty()) {
    const std::string source = scene.setup_file ? scene.setup_file->string() : name + ": model.setup";
    const DeformationSetup setup = parse_setup_json(scene.setup_text, source, *m_mesh, m_grid);
    if (setup.probe)
      throw InputError(fmt::format("{}: a scene's probe comes from its trajectory, not the setup", source));
    m_materials = setup.materials;
    m_conditions = setup.conditions;
    m_have_setup = true;
  } else if (!scene.mesh) {
    m_materials = demo::phantom_materials(*m_mesh);
    m_conditions.fixed = demo::bottom_nodes(*m_mesh);
    m_have_setup = true;
  }
  build_model(scene.model);
}

void ScenePlayer::build_simulator(const Probe& probe, const UltrasoundSettings& settings) {
  if (!source_kind(m_scene.source).makes_ultrasound) {
    settings.beam.validate(m_scene.file.string() + ": ultrasound.beam");  // the simulator checks it otherwise
    m_simulator.reset();                                                  // sliced only
  } else if (m_scene.source == SceneSource::Ct || m_scene.source == SceneSource::Labels)
    m_simulator = std::make_unique<UltrasoundSimulator>(
        *m_mesh, m_volume, m_scene.source == SceneSource::Ct ? AnatomyKind::Ct : AnatomyKind::Labels, m_speckle,
        m_scene.tissues, probe, settings);
  else
    m_simulator = std::make_unique<UltrasoundSimulator>(*m_mesh, m_volume, probe, settings);
}

void ScenePlayer::set_probe(const Probe& probe, const UltrasoundSettings& settings) {
  probe.validate(m_scene.file.string() + ": probe");
  build_simulator(probe, settings);  // first: a probe the simulator refuses changes nothing
  m_scene.probe = probe;
  m_scene.ultrasound = settings;
}

void ScenePlayer::set_model(const std::string& model) {
  build_model(model);
  m_scene.model = model;
}

void ScenePlayer::build_model(const std::string& model) {
  const std::string name = m_scene.file.string();
  std::vector<std::int32_t> candidates;
  if (model != "none" && !m_have_setup)
    throw InputError(fmt::format("{}: the {} model needs a \"setup\" (materials and fixed nodes) for the mesh {}", name,
                                 model, m_scene.mesh ? m_scene.mesh->string() : "phantom"));
  if (model == "condensed-linear") {
    if (!m_conditions.prescribed.empty() || !m_conditions.forces.empty())
      throw InputError(
          fmt::format("{}: model.type condensed-linear takes fixed nodes only (no prescribed "
                      "displacements or forces besides the probe); use linear for those",
                      name));
    // The nodes the probe can touch: the condensation is exact for each of them, and costs a
    // frame nothing per candidate out of contact.
    if (m_scene.reach == ProbeReach::Mesh) {
      std::vector<bool> fixed(m_mesh->num_nodes(), false);
      for (std::int32_t n : m_conditions.fixed) fixed[static_cast<std::size_t>(n)] = true;
      for (std::int32_t n : m_mesh->boundary_nodes())
        if (!fixed[static_cast<std::size_t>(n)]) candidates.push_back(n);
    } else {
      for (double t : m_times)
        for (const PrescribedDisplacement& c : probe_contact(*m_mesh, face_at(m_scene.trajectory.at(t))))
          candidates.push_back(c.node);
    }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    if (candidates.empty())
      throw InputError(fmt::format("{}: condensed-linear: the probe touches no free node of the mesh", name));
    if (m_notice)
      m_notice(fmt::format("condensing linear FEM onto the {} nodes the probe {}", candidates.size(),
                           m_scene.reach == ProbeReach::Mesh ? "can touch (the free surface)" : "touches"));
  }
  m_model = make_deformation_model(model, *m_mesh, m_materials,
                                   ModelOptions{m_scene.integration, m_scene.newton, m_conditions.fixed, candidates});
}

ProbeFace ScenePlayer::face_at(const ProbePose& pose) const {
  // The face where the pose puts it: nodes behind it are pushed onto it (indentation 0 from here).
  Probe probe = m_scene.probe;
  probe.pose = pose;
  return probe.contact_face(0.0);
}

std::vector<Vec3> ScenePlayer::deform(const ProbePose& pose, SceneFrame& frame) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<Vec3> x(m_mesh->rest_nodes().begin(), m_mesh->rest_nodes().end());
  if (!m_model) return x;
  const std::vector<PrescribedDisplacement> contact = probe_contact(*m_mesh, face_at(pose));
  frame.contact_nodes = contact.size();
  BoundaryConditions bc = m_conditions;
  bc.prescribed.insert(bc.prescribed.end(), contact.begin(), contact.end());
  m_model->set_boundary_conditions(bc);
  frame.solve = m_model->solve();
  if (!frame.solve.converged)
    throw InputError(fmt::format("{}: frame {} (t = {} s): the {} model did not converge: {}", m_scene.file.string(),
                                 frame.index, frame.time_s, m_model->name(), frame.solve.message));
  const std::span<const Vec3> u = m_model->displacements();
  for (std::size_t n = 0; n < x.size(); ++n) x[n] += u[n];
  frame.deform_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return x;
}

SceneFrame ScenePlayer::render(std::size_t k) {
  return render_frame(m_scene.trajectory.at(m_times.at(k)), m_times.at(k), k);
}

SceneFrame ScenePlayer::render_pose(const ProbePose& pose, double time_s) { return render_frame(pose, time_s, 0); }

SceneFrame ScenePlayer::deform_to(const ProbePose& pose, double time_s) { return deform_frame(pose, time_s, 0); }

SceneFrame ScenePlayer::deform_frame(const ProbePose& pose, double time_s, std::size_t index) {
  pose.validate(m_scene.file.string() + ": probe pose");
  SceneFrame frame;
  frame.index = index;
  frame.time_s = time_s;
  frame.pose = pose;
  m_deformed = deform(frame.pose, frame);
  return frame;
}

SceneFrame ScenePlayer::render_frame(const ProbePose& pose, double time_s, std::size_t index) {
  if (!m_simulator)
    throw InputError(
        fmt::format("{}: an mr source makes no ultrasound; it is sliced only (warpslice-probe --modality "
                    "slice, or warpslice slice)",
                    m_scene.file.string()));
  SceneFrame frame = deform_frame(pose, time_s, index);
  frame.image = &m_simulator->render(frame.pose, m_deformed);
  return frame;
}

}  // namespace warpslice
