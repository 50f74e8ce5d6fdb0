/* LD_PRELOADed into the ASan + UBSan test run (tools/run-tests.sh): dlclose()
 * does nothing, so every shared library stays mapped until the process exits.
 *
 * The Vulkan loader unloads the driver (lavapipe) and the layers (the Khronos
 * validation layer) at vkDestroyInstance. LeakSanitizer checks for leaks at
 * exit, after that: it then sees the objects that only an unloaded library's
 * globals pointed to as leaked, and it cannot name the library that allocated
 * them ("<unknown module>"), so no suppression can single them out. With the
 * libraries kept loaded, lavapipe reports nothing and what the validation
 * layer leaks carries its name (tools/sanitizers/lsan.supp). shellik itself
 * never calls dlopen or dlclose; nothing here changes what the tests run. */
int dlclose(void* handle) {
  (void)handle;
  return 0;
}
