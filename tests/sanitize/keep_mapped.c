/* Linked into every executable of the sanitizer build (RETEX_SANITIZE) and
 * nowhere else: dlclose() leaves the library mapped until the process exits.
 *
 * Why: LeakSanitizer names a leak's frames when the process exits. The
 * Vulkan loader unloads the driver (Mesa's lavapipe, libvulkan_lvp.so) in
 * vkDestroyInstance, so a block the driver allocated once and keeps in its
 * globals for the life of the process is reported from "<unknown module>"
 * frames, and no suppression can match it by name (issue 19: Mesa's CPU
 * detection allocates its L3-cache table on AMD Zen only). With the driver
 * still mapped the block is either still reachable from its globals or
 * reported with the driver's name, which tests/lsan.supp then matches like
 * the other third-party drivers. The loader and ICD loader dlopen() the same
 * file again on the next instance, which just takes another reference.
 *
 * The definition in the executable takes precedence over libc's (and over
 * the sanitizer runtime's interceptor, which only forwards to it). */
#include <dlfcn.h>

int dlclose(void *handle)
{
	(void)handle;
	return 0;
}
