// The ImGui transfer-function editor: the opacity curve over a log-scaled histogram of the
// volume, a colour strip below it, and window/level. Edits go through tf_edit.h.
//
//   curve:  drag a point to move it, double-click to add one, right-click to remove one,
//           middle-drag (or ctrl+left-drag) for window/level: sideways moves, up widens
//   strip:  click a colour point to pick its colour, drag to move, double-click to add,
//           right-click to remove
#pragma once
#include <cstdint>
#include <vector>

#include "viewer/tf_edit.h"

namespace voltex {

struct TfEditorState {
    int drag_opacity = -1;  // index of the opacity point being dragged
    int drag_color = -1;    // index of the colour point being dragged
    int picked_color = -1;  // colour point whose picker is open
    bool dragging_window = false;
    TfWindow window_start;  // window/level when the drag began
};

// Returns true when `tf` changed this frame.
bool tf_editor(TfEditorState& state, TransferFunction& tf, const std::vector<uint64_t>& histogram,
               const TfAxis& axis);

}  // namespace voltex
