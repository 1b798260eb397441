// Force-included (-include) in the fuzz build only. Debian's ITK 5.2 wrote
// its compiler detection header for GCC alone and stops with "Unsupported
// compiler" under clang; clang speaks the same GNU dialect, so the header is
// read once here as GCC 12 would read it, and its include guard keeps ITK
// from reading it again.
#if defined(__clang__) && defined(__cplusplus) && __has_include(<itk_compiler_detection.h>)
#pragma push_macro("__clang__")
#pragma push_macro("__GNUC__")
#pragma push_macro("__GNUC_MINOR__")
#undef __clang__
#undef __GNUC__
#undef __GNUC_MINOR__
#define __GNUC__ 12
#define __GNUC_MINOR__ 2
#include <itk_compiler_detection.h>
#pragma pop_macro("__GNUC_MINOR__")
#pragma pop_macro("__GNUC__")
#pragma pop_macro("__clang__")
#endif
