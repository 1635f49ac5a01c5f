// The program's loadable parts (libballistic_drawing.so, libballistic_server.so): found beside
// the program (the build tree), then in ../lib/ballistic/ from it (an install), so that the
// libraries they bring load only for the commands that use them.
#pragma once

namespace ballistic::experiment {

// The entry point `symbol` of `library`, loaded on first use and never closed. Throws
// CommandError ("USER needs LIBRARY (looked in ...)") naming where it looked and why it could
// not be loaded.
void* plugin_entry(const char* library, const char* symbol, const char* user);

}  // namespace ballistic::experiment
