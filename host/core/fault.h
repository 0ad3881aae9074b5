/*
 * Fault injection for tests (docs/hardening.md): with the CMake option
 * RETEX_FAULT_INJECTION, every guarded call (allocation through the core
 * helpers, file writes in core/fs.c, clCreateBuffer and clEnqueue*, and
 * vkAllocateMemory) counts as one hit, and RETEX_FAULT=k makes the k-th hit
 * of the process fail the way the real call fails (NULL, CL_OUT_OF_RESOURCES,
 * VK_ERROR_OUT_OF_DEVICE_MEMORY, a write with ENOSPC). RETEX_FAULT_COUNT=FILE
 * writes, at exit, one line per call site: "FIRST LAST COUNT SITE" (hit
 * numbers, 1-based), and "injected K SITE" when a fault was injected.
 * RETEX_FAULT_SITE=TEXT makes k count only the hits of sites whose name
 * contains TEXT (RETEX_FAULT=3 RETEX_FAULT_SITE=cJSON: the third cJSON
 * allocation fails).
 *
 * Without the option RX_FAULT() is the constant 0 and nothing here is built.
 */
#ifndef RX_CORE_FAULT_H
#define RX_CORE_FAULT_H

#define RX_FAULT_STR2(x) #x
#define RX_FAULT_STR(x)  RX_FAULT_STR2(x)
/* "host/core/fs.c:80 write": the place and what is guarded there. */
#define RX_FAULT_SITE(what) __FILE__ ":" RX_FAULT_STR(__LINE__) " " what

#ifdef RETEX_FAULT_INJECTION
/* Counts one hit of site (a string literal); 1 when this hit must fail.
 * Thread-safe; site must live for the whole process. */
int rx_fault_hit(const char *site);
#define RX_FAULT(what)    rx_fault_hit(RX_FAULT_SITE(what))
#define RX_FAULT_AT(site) rx_fault_hit(site)
#else
#define RX_FAULT(what)    0
#define RX_FAULT_AT(site) 0
#endif

#endif
