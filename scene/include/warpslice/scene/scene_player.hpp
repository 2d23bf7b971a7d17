#pragma once
// Plays a scene: loads its mesh, volumes and model once, then renders any frame of its
// trajectory: the probe's pose at that time, its face pressing the tissue (contact as in
// probe_contact), the model solved for that contact, and the ultrasound frame through it.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "warpslice/core/mesh.hpp"
#include "warpslice/core/unstructured_grid.hpp"
#include "warpslice/core/volume.hpp"
#include "warpslice/modalities/ultrasound_simulator.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/material.hpp"
#include "warpslice/scene/scene.hpp"

namespace warpslice {

struct SceneFrame {
  std::size_t index = 0;
  double time_s = 0;
  ProbePose pose;
  const UltrasoundFrame* image = nullptr;  ///< valid until the next render
  std::size_t contact_nodes = 0;
  double deform_seconds = 0;
  SolveReport solve;
};

class ScenePlayer {
 public:
  /// Reads and prepares everything, checking every frame's pose against the mesh (InputError
  /// naming the scene file and the frame for a probe whose image plane misses the mesh).
  /// `progress(label, fraction)` reports long steps (speckle synthesis, the model's
  /// precomputation); `notice` one-line messages.
  ScenePlayer(const Scene& scene, std::function<void(const std::string&, double)> progress = {},
              std::function<void(const std::string&)> notice = {});
  ~ScenePlayer();

  const Scene& scene() const { return m_scene; }
  const Mesh& mesh() const { return *m_mesh; }
  /// The mesh file's grid, with its point and cell data (the demo phantom's: its cells alone).
  const UnstructuredGrid& grid() const { return m_grid; }
  std::size_t num_frames() const { return m_times.size(); }
  /// The speckle envelope volume of a ct or labels source (synthesized or read); empty otherwise.
  const Volume& speckle() const { return m_speckle; }
  double frame_time(std::size_t k) const { return m_times[k]; }

  /// Deforms and renders frame k. Throws InputError if the model fails to converge, and for an
  /// MR scene (sliced only: see deform_to).
  SceneFrame render(std::size_t k);
  /// The same for a probe at any pose (a live probe, not the trajectory's); `time_s` is only
  /// reported back. The pose must be valid (InputError otherwise).
  SceneFrame render_pose(const ProbePose& pose, double time_s = 0.0);
  /// Only the deformation for a probe at `pose` (deformed_nodes() then holds it): for views
  /// other than the ultrasound frame. The returned frame has no image.
  SceneFrame deform_to(const ProbePose& pose, double time_s = 0.0);
  /// Another probe (type, depth, pixel size) or beam for the frames to come; the old one stays
  /// when the new one is refused (InputError).
  void set_probe(const Probe& probe, const UltrasoundSettings& settings);
  /// Another deformation model ("none", "condensed-linear", "linear", "corotational",
  /// "mass-spring") with the scene's materials and fixed nodes; the old one stays on InputError.
  void set_model(const std::string& model);
  /// The scene's volume: the echo volume, the CT (HU) or the label volume.
  const Volume& volume() const { return m_volume; }
  /// The display chain of the frames to come (live controls).
  void set_display(DisplayChain display) {
    if (m_simulator) m_simulator->set_display(std::move(display));
  }
  /// Null for an MR scene, which is sliced only.
  const UltrasoundSimulator* simulator() const { return m_simulator.get(); }
  /// The deformed node positions of the last render (the rest mesh before the first).
  std::span<const Vec3> deformed_nodes() const { return m_deformed; }

 private:
  ProbeFace face_at(const ProbePose& pose) const;
  void build_simulator(const Probe& probe, const UltrasoundSettings& settings);
  void build_model(const std::string& model);
  SceneFrame render_frame(const ProbePose& pose, double time_s, std::size_t index);
  SceneFrame deform_frame(const ProbePose& pose, double time_s, std::size_t index);
  std::vector<Vec3> deform(const ProbePose& pose, SceneFrame& frame);

  Scene m_scene;
  std::function<void(const std::string&)> m_notice;
  std::unique_ptr<Mesh> m_mesh;
  UnstructuredGrid m_grid;
  std::vector<double> m_times;
  Volume m_volume, m_speckle;
  BoundaryConditions m_conditions;
  MaterialMap m_materials;
  bool m_have_setup = false;  // materials and fixed nodes known: a model can be built
  std::unique_ptr<DeformationSource> m_model;
  std::unique_ptr<UltrasoundSimulator> m_simulator;
  std::vector<Vec3> m_deformed;
};

}  // namespace warpslice
