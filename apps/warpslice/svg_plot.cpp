#include "svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

namespace warpslice::cli {

std::string speed_error_svg(const nlohmann::json& report) {
  constexpr double kWidth = 640, kHeight = 420, kLeft = 70, kRight = 160, kTop = 20, kBottom = 50;
  double t_lo = 1e300, t_hi = 0, e_lo = 1e300, e_hi = 0;
  for (const auto& r : report["runs"]) {
    const double t = std::max(1e-4, r["frame_ms"].get<double>()), e = std::max(1e-5, r["displacement_error"].get<double>());
    t_lo = std::min(t_lo, t), t_hi = std::max(t_hi, t), e_lo = std::min(e_lo, e), e_hi = std::max(e_hi, e);
  }
  const double lt0 = std::floor(std::log10(t_lo)), lt1 = std::ceil(std::log10(t_hi)) + (t_hi == t_lo);
  const double le0 = std::floor(std::log10(e_lo)), le1 = std::ceil(std::log10(e_hi)) + (e_hi == e_lo);
  auto px = [&](double t) { return kLeft + (std::log10(t) - lt0) / (lt1 - lt0) * (kWidth - kLeft - kRight); };
  auto py = [&](double e) { return kHeight - kBottom - (std::log10(e) - le0) / (le1 - le0) * (kHeight - kTop - kBottom); };
  std::string svg = fmt::format(R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="12">)svg"
                                "\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n", kWidth, kHeight);
  for (double d = lt0; d <= lt1; ++d)
    svg += fmt::format(R"svg(<line x1="{0:.1f}" y1="{1}" x2="{0:.1f}" y2="{2}" stroke="#ddd"/><text x="{0:.1f}" y="{3}" text-anchor="middle">1e{4:.0f}</text>)svg" "\n",
                       px(std::pow(10, d)), kTop, kHeight - kBottom, kHeight - kBottom + 16, d);
  for (double d = le0; d <= le1; ++d)
    svg += fmt::format(R"svg(<line x1="{0}" y1="{1:.1f}" x2="{2}" y2="{1:.1f}" stroke="#ddd"/><text x="{3}" y="{1:.1f}" text-anchor="end" dy="4">1e{4:.0f}</text>)svg" "\n",
                       kLeft, py(std::pow(10, d)), kWidth - kRight, kLeft - 6, d);
  svg += fmt::format(R"svg(<text x="{}" y="{}" text-anchor="middle">ms per step (deformation only)</text>)svg" "\n", (kLeft + kWidth - kRight) / 2, kHeight - 10);
  svg += fmt::format(R"svg(<text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">displacement error (of largest)</text>)svg" "\n",
                     (kTop + kHeight - kBottom) / 2, (kTop + kHeight - kBottom) / 2);
  const std::map<std::string, std::string> colours = {
      {"linear-fast", "#1b9e77"}, {"linear-full", "#7570b3"}, {"corotational", "#d95f02"}, {"mass-spring", "#e7298a"}};
  std::map<std::string, std::string> paths;
  for (const auto& r : report["runs"]) {
    const std::string model = r["model"].get<std::string>();
    const double x = px(std::max(1e-4, r["frame_ms"].get<double>())), y = py(std::max(1e-5, r["displacement_error"].get<double>()));
    paths[model] += fmt::format("{}{:.1f},{:.1f}", paths[model].empty() ? "M" : " L", x, y);
    svg += fmt::format(R"svg(<circle cx="{:.1f}" cy="{:.1f}" r="4" fill="{}"><title>{} {} nodes</title></circle>)svg" "\n", x, y,
                       colours.count(model) ? colours.at(model) : "black", model, r["nodes"].get<int>());
  }
  int row = 0;
  for (const auto& [model, path] : paths) {
    const std::string colour = colours.count(model) ? colours.at(model) : "black";
    svg += fmt::format(R"svg(<path d="{}" fill="none" stroke="{}"/>)svg" "\n", path, colour);
    svg += fmt::format(R"svg(<circle cx="{}" cy="{}" r="4" fill="{}"/><text x="{}" y="{}" dy="4">{}</text>)svg" "\n",
                       kWidth - kRight + 16, kTop + 10 + 18 * row, colour, kWidth - kRight + 26, kTop + 10 + 18 * row, model);
    ++row;
  }
  return svg + "</svg>\n";
}

}  // namespace warpslice::cli
