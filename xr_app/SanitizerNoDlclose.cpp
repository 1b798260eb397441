// The sanitizer builds only (THINVOL_FUZZ, THINVOL_SANITIZE): dlclose does
// nothing. LeakSanitizer checks at exit, after the Vulkan loader has closed
// the driver it opened (lavapipe, its LLVM) and the OpenXR loader its
// runtime; the frames of a leak in a closed library are "<unknown module>",
// which no suppression can match (google/sanitizers#89). Kept open, they
// name their library, and tests/lsan.supp can name what is third-party.
extern "C" int dlclose(void*) { return 0; }
