// ballistic::display: everything that touches OpenGL. The GLFW window and context, the renderer
// (character or sphere, shadows, motion blur, MSAA), frame pacing with late-frame counts (on a
// clock of its own, or on the refresh times a browser gives), text screens and keys, and
// offscreen capture to PNG; compiled with emscripten, the window, renderer and pacing for a page.
// Depends on core and stimulus (GLFW, epoxy and OpenImageIO privately); its GL helpers stay in
// display/src, in ballistic::display::detail.
//
// The namespace scheme, the same in every module, is written once in ballistic/core.h.
#pragma once

#include "ballistic/display/offscreen.h"
#include "ballistic/display/pacing.h"
#include "ballistic/display/presenter.h"
#include "ballistic/display/renderer.h"
#include "ballistic/display/scene.h"
#include "ballistic/display/screens.h"
#include "ballistic/display/window.h"
