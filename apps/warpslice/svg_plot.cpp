#include "svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

namespace warpslice::cli {

std::string speed_error_svg(const nlohmann::json& report) {
  constexpr double kWidth = 740, kHeight = 420, kLeft = 70, kRight = 240, kTop = 20, kBottom = 50;
  double t_lo = 1e300, t_hi = 0, e_lo = 1e300, e_hi = 0;
  for (const auto& r : report["runs"]) {
    const double t = std::max(1e-4, r["frame_ms"].get<double>()),
                 e = std::max(1e-5, r["displacement_error"].get<double>());
    t_lo = std::min(t_lo, t), t_hi = std::max(t_hi, t), e_lo = std::min(e_lo, e), e_hi = std::max(e_hi, e);
  }
  const double lt0 = std::floor(std::log10(t_lo)), lt1 = std::ceil(std::log10(t_hi)) + (t_hi == t_lo);
  const double le0 = std::floor(std::log10(e_lo)), le1 = std::ceil(std::log10(e_hi)) + (e_hi == e_lo);
  auto px = [&](double t) { return kLeft + (std::log10(t) - lt0) / (lt1 - lt0) * (kWidth - kLeft - kRight); };
  auto py = [&](double e) {
    return kHeight - kBottom - (std::log10(e) - le0) / (le1 - le0) * (kHeight - kTop - kBottom);
  };
  std::string svg = fmt::format(
      R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="12">)svg"
      "\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      kWidth, kHeight);
  for (double d = lt0; d <= lt1; ++d)
    svg += fmt::format(
        R"svg(<line x1="{0:.1f}" y1="{1}" x2="{0:.1f}" y2="{2}" stroke="#ddd"/><text x="{0:.1f}" y="{3}" text-anchor="middle">1e{4:.0f}</text>)svg"
        "\n",
        px(std::pow(10, d)), kTop, kHeight - kBottom, kHeight - kBottom + 16, d);
  for (double d = le0; d <= le1; ++d)
    svg += fmt::format(
        R"svg(<line x1="{0}" y1="{1:.1f}" x2="{2}" y2="{1:.1f}" stroke="#ddd"/><text x="{3}" y="{1:.1f}" text-anchor="end" dy="4">1e{4:.0f}</text>)svg"
        "\n",
        kLeft, py(std::pow(10, d)), kWidth - kRight, kLeft - 6, d);
  svg += fmt::format(R"svg(<text x="{}" y="{}" text-anchor="middle">ms per step (deformation only)</text>)svg"
                     "\n",
                     (kLeft + kWidth - kRight) / 2, kHeight - 10);
  svg += fmt::format(
      R"svg(<text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">displacement error (of largest)</text>)svg"
      "\n",
      (kTop + kHeight - kBottom) / 2, (kTop + kHeight - kBottom) / 2);
  const std::map<std::string, std::string> colours = {
      {"linear-fast", "#1b9e77"}, {"linear-full", "#7570b3"}, {"corotational", "#d95f02"}, {"mass-spring", "#e7298a"}};
  struct Series {
    std::string path, colour;
    bool dashed = false;
  };
  std::map<std::string, Series> paths;
  for (const auto& r : report["runs"]) {
    // One line per model and element type; other element types than linear tets dashed.
    const std::string model = r["model"].get<std::string>();
    const std::string elements = r["elements"].get<std::string>();
    const std::string series = elements == "linear tets" ? model : model + ", " + elements;
    const double x = px(std::max(1e-4, r["frame_ms"].get<double>())),
                 y = py(std::max(1e-5, r["displacement_error"].get<double>()));
    auto& [path, colour, dashed] = paths[series];
    path += fmt::format("{}{:.1f},{:.1f}", path.empty() ? "M" : " L", x, y);
    const std::string base = model.starts_with("corotational") ? "corotational" : model;
    colour = colours.count(base) ? colours.at(base) : "black";
    dashed = elements != "linear tets";
    svg += fmt::format(R"svg(<circle cx="{:.1f}" cy="{:.1f}" r="4" fill="{}"><title>{} {} nodes</title></circle>)svg"
                       "\n",
                       x, y, colour, series, r["nodes"].get<int>());
  }
  int row = 0;
  for (const auto& [name, series] : paths) {
    svg += fmt::format(R"svg(<path d="{}" fill="none" stroke="{}"{}/>)svg"
                       "\n",
                       series.path, series.colour, series.dashed ? R"( stroke-dasharray="5 3")" : "");
    svg += fmt::format(R"svg(<circle cx="{}" cy="{}" r="4" fill="{}"/><text x="{}" y="{}" dy="4">{}</text>)svg"
                       "\n",
                       kWidth - kRight + 16, kTop + 10 + 18 * row, series.colour, kWidth - kRight + 26,
                       kTop + 10 + 18 * row, name);
    ++row;
  }
  return svg + "</svg>\n";
}

}  // namespace warpslice::cli
