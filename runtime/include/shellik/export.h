/* SHELLIK_API: what a shared shellik runtime exports (the C interface of
 * shellik_c.h and the public C++ API). The runtime is built with hidden
 * visibility, so nothing else leaves a shared library. A static runtime sets
 * SHELLIK_STATIC for its users (the CMake targets and shellik.pc carry it),
 * and the macro is then empty. C and C++. */
#ifndef SHELLIK_EXPORT_H
#define SHELLIK_EXPORT_H

#if defined(SHELLIK_STATIC)
#define SHELLIK_API
#elif defined(_WIN32) || defined(__CYGWIN__)
#if defined(SHELLIK_BUILDING_RUNTIME)
#define SHELLIK_API __declspec(dllexport)
#else
#define SHELLIK_API __declspec(dllimport)
#endif
#elif defined(__GNUC__) || defined(__clang__)
#define SHELLIK_API __attribute__((visibility("default")))
#else
#define SHELLIK_API
#endif

/* SHELLIK_HIDDEN: a class inside an exported one that must stay internal
 * (a pimpl's Impl), since nested classes take the enclosing class's
 * visibility. Only for a shared runtime: in a static one SHELLIK_API is
 * empty, and GCC refuses (-Wattributes) a class of default visibility with a
 * field of hidden type (the unique_ptr<Impl>) where users compile with
 * default visibility. */
#if (defined(__GNUC__) || defined(__clang__)) && !defined(_WIN32) && !defined(__CYGWIN__) && \
    !defined(SHELLIK_STATIC)
#define SHELLIK_HIDDEN __attribute__((visibility("hidden")))
#else
#define SHELLIK_HIDDEN
#endif

#endif /* SHELLIK_EXPORT_H */
