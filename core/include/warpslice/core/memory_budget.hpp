#pragma once
// One process-wide ceiling on the memory a single piece of work may claim. Readers check the sizes
// a file announces against it before they allocate, and long work (meshing, solving) checks its
// estimate before it starts, so an absurd input is refused with the number instead of exhausting
// the machine or surfacing as std::bad_alloc.
#include <cstdint>
#include <string>

namespace warpslice {

/// The default: three quarters of the machine's physical memory (8 GiB if that cannot be read).
std::uint64_t default_memory_budget();
/// The current ceiling in bytes.
std::uint64_t memory_budget();
/// Sets the ceiling (the CLI's --max-memory); 0 restores the default.
void set_memory_budget(std::uint64_t bytes);

/// Throws InputError "<what> needs <bytes>, above the memory budget of <budget> (--max-memory)"
/// when `bytes` exceeds the budget. `what` names the file or the work ("f.mha: 1000 x 1000 x 1000
/// voxels of MET_FLOAT").
void require_memory(double bytes, const std::string& what);

/// "1.5 GiB", "640 KiB": a size for messages.
std::string human_bytes(double bytes);

/// Parses "512M", "8G", "2.5GiB", "1000000" (bytes) for --max-memory; throws InputError otherwise.
std::uint64_t parse_memory_size(const std::string& text);

}  // namespace warpslice
