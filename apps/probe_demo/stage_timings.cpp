#include "stage_timings.hpp"

#include <algorithm>

namespace warpslice::probe_demo {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

void StageTimings::add(const LiveFrame& f) {
  const auto keep = [this](std::vector<double>& times, double value) {
    times.push_back(value);
    if (m_capacity > 0 && times.size() > m_capacity) times.erase(times.begin());
  };
  keep(m_deformation, f.deform_seconds);
  keep(m_slicing, f.slice_seconds);
  keep(m_acoustics, f.acoustic_seconds);
  keep(m_display, f.display_seconds);
}

StageMedians StageTimings::medians() const {
  std::vector<double> total(m_deformation.size());
  for (std::size_t k = 0; k < total.size(); ++k)
    total[k] = m_deformation[k] + m_slicing[k] + m_acoustics[k] + m_display[k];
  return {median(m_deformation), median(m_slicing), median(m_acoustics), median(m_display), median(total)};
}

}  // namespace warpslice::probe_demo
