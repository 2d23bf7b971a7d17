"""warpslice: exact images of deformed tissue (ultrasound B-mode, CT and MR slices) on numpy.

Meshes, volumes, image planes, the exact slicer and the deformation models of the C++ library,
with numpy arrays in and out::

    import warpslice as ws
    mesh = ws.read_mesh("mesh.vtu")
    volume = ws.read_volume("reference.mha")
    model = ws.Model("corotational", mesh, "setup.json")
    model.solve()
    frame = ws.Slicer(mesh, volume).slice(ws.read_plane("plane.json"), model.deformed_nodes())
    frame.image  # (height, width) float32, the values the CLI writes

and the modality chain: UltrasoundSimulator (B-mode frames from an echo volume, or from CT or
labels with speckle), DisplayChain, WindowLevel (CT/MR display) and make_speckle_envelope, with
settings as the dicts of a scene file's sections.

Errors in the input raise warpslice.InputError (a ValueError), files that cannot be opened or
written warpslice.IoError (an OSError), each with the library's one-line message.
"""

from ._warpslice import (
    ImagePlane,
    InputError,
    IoError,
    Mesh,
    Model,
    Probe,
    SliceResult,
    Slicer,
    Volume,
    models,
    read_mesh,
    read_plane,
    read_probe,
    read_volume,
    write_image,
    write_mesh,
    write_volume,
)

try:  # with the apps' scene player (a build with the CLI), whose reader takes the modalities' settings
    from ._warpslice import (
        DisplayChain,
        ScenePlayer,
        UltrasoundFrame,
        UltrasoundSimulator,
        WindowLevel,
        ct_window_presets,
        make_speckle_envelope,
        make_speckle_volume,
        run_scene,
        scene_frame_times,
    )
except ImportError:  # pragma: no cover
    DisplayChain = ScenePlayer = UltrasoundFrame = UltrasoundSimulator = WindowLevel = None
    ct_window_presets = make_speckle_envelope = make_speckle_volume = run_scene = scene_frame_times = None

__all__ = [
    "DisplayChain",
    "ImagePlane",
    "InputError",
    "IoError",
    "Mesh",
    "Model",
    "Probe",
    "ScenePlayer",
    "SliceResult",
    "Slicer",
    "UltrasoundFrame",
    "UltrasoundSimulator",
    "Volume",
    "WindowLevel",
    "ct_window_presets",
    "make_speckle_envelope",
    "make_speckle_volume",
    "models",
    "read_mesh",
    "read_plane",
    "read_probe",
    "read_volume",
    "run_scene",
    "scene_frame_times",
    "write_image",
    "write_mesh",
    "write_volume",
]
