// The ImGui panels of the viewer: settings and statistics, per-volume visibility, the TF
// editor, encode progress, the help overlay listing the keys, and the "interactive" note.
// They read the app's state and act through its public methods, like keys and scripts.
#pragma once
#include "viewer/tf_editor.h"

namespace voltex {

class ViewerApp;

// Between ImGuiLayer::begin_frame() and end_frame().
void draw_viewer_ui(ViewerApp& app, TfEditorState& editor);

// The key and mouse bindings, one "keys: what" per line, for the help overlay and --help.
const char* viewer_bindings_text();

}  // namespace voltex
