#pragma once
// Undoing the moves of a re-landing pass around the folds it made (internal to fitting/refine and
// fitting/post's crowding relaxation; a header so the rule is tested on its own).

#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"

namespace station::refine::detail {

// `trial` is `current` with the vertices flagged in `moved` moved. `newFolds(positions)` lists the
// triangles those positions fold that `current` did not. Every fold left is ended by undoing (trial back to
// current, moved cleared) the moves of its corners and of their neighbours `nb`, repeated up to `rounds`
// times, so the rest of the pass keeps its moves: one stubborn fold no longer costs the whole pass. A fold
// that no move of the pass touches cannot be undone this way; then, as a last resort, every move is undone.
// Returns how many moves were undone.
template <typename NewFolds>
Result<std::size_t> undoMovesAroundFolds(const std::vector<Tri>& triangles,
                                         const std::vector<std::vector<std::uint32_t>>& nb,
                                         NewFolds& newFolds, const std::vector<Vec3>& current,
                                         std::vector<Vec3>& trial, std::vector<std::uint8_t>& moved,
                                         int rounds = 8) {
  std::size_t undone = 0;
  auto undo = [&](std::uint32_t v) {
    if (!moved[v]) return false;
    moved[v] = 0;
    trial[v] = current[v];
    ++undone;
    return true;
  };
  for (int round = 0;; ++round) {
    STATION_ASSIGN_OR_RETURN(const std::vector<std::uint32_t> left, newFolds(trial));
    if (left.empty()) return undone;
    if (round == rounds) break;
    bool any = false;
    for (std::uint32_t tri : left)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = triangles[tri][k];
        any = undo(v) || any;
        for (std::uint32_t u : nb[v])
          any = undo(u) || any;
      }
    if (!any) break;  // folds no move of the pass touches
  }
  for (std::size_t v = 0; v < moved.size(); ++v)
    undo(static_cast<std::uint32_t>(v));
  return undone;
}

}  // namespace station::refine::detail
