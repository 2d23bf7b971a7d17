#pragma once
// `warpslice bench`, section 8: the ultrasound chain (display chain, elevational beam, CT to
// ultrasound, a whole scene run), timed on all threads.
#include <functional>
#include <utility>

#include <nlohmann/json.hpp>

namespace warpslice::cli {

/// `alternate(frames, a, b)`: the medians (ms) of a and b timed in alternation.
nlohmann::json bench_ultrasound(
    int frames, bool quick,
    const std::function<std::pair<double, double>(int, std::function<void()>, std::function<void()>)>& alternate);
void print_ultrasound(const nlohmann::json& report);

}  // namespace warpslice::cli
