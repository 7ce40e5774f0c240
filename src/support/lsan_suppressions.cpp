// LeakSanitizer's default suppressions, linked into every executable of a sanitised build
// (SKYMBD_SANITIZE; CMakeLists.txt adds this object to skymbd::core's users).
//
// CLN, the number library under GiNaC (which differentiates the model's expressions), allocates
// 26 bytes in its static initialisation (cl_prin_globals_init_helper -> cl_make_heap_string) and
// never frees them: every binary that links libcln.so reports it, even an empty main(), and
// gtest's test discovery at build time fails on it. Its stack is cut short (CLN has no frame
// pointers), hence a match on the library, not on the function.
extern "C" const char* __lsan_default_suppressions() { return "leak:libcln.so\n"; }
extern "C" const char* __lsan_default_options() { return "print_suppressions=0"; }
