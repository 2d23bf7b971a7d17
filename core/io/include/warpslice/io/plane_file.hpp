#pragma once
// Image planes as JSON: {"origin":[x,y,z], "u":[..], "v":[..], "spacing":[su,sv], "size":[W,H]}.
#include <filesystem>
#include <string>

#include "warpslice/core/image_plane.hpp"

namespace warpslice {

/// Parses and validates; errors name `source` and the field ("plane.json: \"u\" must be ...").
ImagePlane parse_plane_json(const std::string& text, const std::string& source);
ImagePlane read_plane_file(const std::filesystem::path& path);
std::string plane_to_json(const ImagePlane& plane);

}  // namespace warpslice
