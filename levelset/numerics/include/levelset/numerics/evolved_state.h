#pragma once
/// @file evolved_state.h
/// @brief Saving and loading the result of the first evolution (grid, phi, tracked surfels,
/// step count, time), so a later run never evolves again; text exports for plotting.
///
/// File layout (all integers and floats little-endian; documented in docs/evolve.md):
/// | offset | size | field |
/// |---|---|---|
/// | 0 | 8 | magic "SLTXEVST" |
/// | 8 | 4 | u32 format version (1) |
/// | 12 | 4 | u32 reserved (0) |
/// | 16 | 8 | u64 surfel count N |
/// | 24 | 8 | i64 steps |
/// | 32 | 8 | f64 time |
/// | 40 | 8 | u64 input fingerprint (input_fingerprint() of the input positions) |
/// | 48 | 8 | u64 length L of the level-set section |
/// | 56 | L | the level set, LevelSet::save() format ("SLTXLSET ...") |
/// | 56+L | 84 N | per surfel: original xyz, position xyz, normal xyz (f64), cell xyz (i32) |
/// The file size must be exactly 56 + L + 84 N; every count is checked against it
/// before anything is allocated.

#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/numerics/level_set.h"
#include "levelset/numerics/surfel_tracker.h"

#include "levelset/base/error.h"

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

namespace levelset::numerics {

/// Thrown on a malformed state file or buffer (message says what and where).
class StateFormatError : public Error {
public:
  explicit StateFormatError(std::string message) : Error(ErrorKind::BadInput, std::move(message)) {}
};

struct EvolvedState {
  std::optional<LevelSet> level_set; ///< phi on the grid (set in every valid state)
  std::vector<TrackedSurfel> surfels;
  std::int64_t steps = 0;
  double time = 0.0;
  std::uint64_t input_fingerprint = 0; ///< identifies the input surfels the state belongs to
};

inline constexpr std::uint32_t kEvolvedStateVersion = 1;

/// FNV-1a (64 bit) over the little-endian bytes of the positions: a cheap identity check
/// that a state file belongs to an input model.
[[nodiscard]] std::uint64_t input_fingerprint(std::span<const Vec3> positions);

/// The state of a finished evolve_surfels() run (copies the level set).
/// @throw levelset::Error (Usage) if the result has no level set
[[nodiscard]] EvolvedState state_from_result(const EvolveResult& result, std::uint64_t fingerprint);

/// Serialises to bytes / parses bytes. @throw StateFormatError on malformed input.
[[nodiscard]] std::vector<std::uint8_t> write_state_memory(const EvolvedState& state);
[[nodiscard]] EvolvedState read_state_memory(std::span<const std::uint8_t> bytes);

/// Writes `path` through a temporary file in the same folder renamed at the end (an
/// existing file is left untouched on failure). @throw levelset::Error (Internal) on I/O errors
void save_state(const std::filesystem::path& path, const EvolvedState& state);
/// @throw levelset::Error (BadInput) if unreadable, StateFormatError (a BadInput Error) if malformed
[[nodiscard]] EvolvedState load_state(const std::filesystem::path& path);

/// Tracked surfels as text, one per line with a header comment:
/// "index x y z nx ny nz x0 y0 z0 [curvature]" (fixed %.9g format).
void write_tracked_text(std::ostream& out, const std::vector<TrackedSurfel>& surfels,
                        std::span<const double> curvatures = {});

} // namespace levelset::numerics
