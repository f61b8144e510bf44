#pragma once
// kage-view's scripted mode: a list of actions, one a line, that drive the real UI (tests, and
// the README's screenshot). The format is in README.md ("kage-view"), in short:
//
//   # a comment
//   select shadow                 # select a node, as a click in the node editor would
//   view preview                  # show a node in the viewer
//   frame 12                      # set the current frame
//   set shadow.opacity 0.8        # set a parameter (text as in a graph file)
//   key shadow.light_azimuth      # key a parameter at the current frame; unkey removes it
//   undo / redo
//   enter shadow / leave          # look into a group, come back out
//   drag light-handle 0.4 0.3     # drag a control with the mouse, through the widget itself:
//   drag ground-line 400          #   light-handle to a point of the disc (radius 1, x right,
//   drag shadow-tip 700 460       #   y toward the viewer), ground-line to an image row,
//   drag shift-handle 500 470     #   shadow-tip and shift-handle to an image point (u v);
//   drag blur-region1 300 420     #   a local blur ellipse's centre, its radius corner
//   drag blur-region1-radius 360 450  # (blur-regionN-radius), a lattice point (lattice-R-C) to
//   drag lattice-0-3 700 380      #   an image point; the boundary line's width, in pixels
//   drag boundary-width 3         #   (the handle sits 16 + 6 x width screen pixels from its tick);
//   drag blur-region-new 200 380 300 440  # draws a new local blur ellipse in that box
//   drag-link background preview.A  # drag in the node editor from an output port to an input
//   mouse-drag 10 10 200 200      # a raw drag between window pixels (optionally: STEPS)
//   click 120 40                  # a click at a window pixel
//   wait-render                   # until the viewer shows the render of what is current
//   wait 5                        # UI frames
//   save out.kage                 # save (no path: the graph's own file)
//   screenshot out.png            # the window as it is now
//   proxy 2                       # the viewer's proxy: 1 full, 2 half, 4 quarter resolution
//   press ctrl+z                  # a key, with modifiers, through the window's key events
//   type Blur                     # text typed into the focused field (the rest of the line)
//   close                         # the window's close button (asks first when unsaved)
//   expect-dialog Unsaved changes # fails unless that dialog is open
//   press-button Quit without saving  # a click on a dialog's button
//   click-node shadow             # a click, a double click, a drag by (DX, DY) screen pixels on
//   double-click-node shadow      #   a node's title bar in the node editor
//   drag-node background 60 40
//   expect-centered shadow        # fails unless the node's title is at the node editor's centre
//
// Parsing checks every line before anything runs; errors name the file and line.
#include <string>
#include <vector>

namespace kage::view {

struct ScriptAction {
    int line = 0;
    std::string verb;
    std::vector<std::string> args;
    std::vector<double> numbers;  // the numeric arguments, for the verbs that take them
    std::string where() const;    // "file:line"
    std::string file;
};

// A key with modifiers, as `press` names it ("ctrl+shift+z"); key is empty when the text names none.
struct KeyChord {
    bool ctrl = false, shift = false, alt = false;
    std::string key;  // a-z, 0-9, tab, enter, escape, delete, backspace, space, f1-f12
};
KeyChord parseKeyChord(const std::string& text);

std::vector<ScriptAction> parseScript(const std::string& text, const std::string& file);
std::vector<ScriptAction> loadScript(const std::string& path);

} // namespace kage::view
