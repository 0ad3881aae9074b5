#include "core/rx.h"

const char *rx_status_str(enum rx_status st)
{
	switch (st) {
	case RX_OK: return "RX_OK: success";
	case RX_ERR_INVALID_ARG: return "RX_ERR_INVALID_ARG: invalid argument";
	case RX_ERR_NOMEM: return "RX_ERR_NOMEM: out of memory";
	case RX_ERR_IO: return "RX_ERR_IO: input/output error";
	case RX_ERR_FORMAT: return "RX_ERR_FORMAT: malformed input";
	case RX_ERR_LIMIT: return "RX_ERR_LIMIT: input beyond a limit";
	case RX_ERR_UNSUPPORTED: return "RX_ERR_UNSUPPORTED: not supported";
	case RX_ERR_NO_DEVICE: return "RX_ERR_NO_DEVICE: no matching device";
	case RX_ERR_OPENCL: return "RX_ERR_OPENCL: OpenCL call failed";
	case RX_ERR_VULKAN: return "RX_ERR_VULKAN: Vulkan call failed";
	case RX_ERR_NOT_CONVERGED: return "RX_ERR_NOT_CONVERGED: solver did not converge";
	case RX_ERR_SINGULAR: return "RX_ERR_SINGULAR: singular system";
	case RX_ERR_NOT_IMPLEMENTED: return "RX_ERR_NOT_IMPLEMENTED: stage not implemented yet";
	case RX_ERR_INTERNAL: return "RX_ERR_INTERNAL: internal error";
	}
	return "RX_ERR_UNKNOWN: unknown status";
}

const char *rx_impl_name(enum rx_impl impl)
{
	switch (impl) {
	case RX_IMPL_CPU: return "cpu";
	case RX_IMPL_OPENCL: return "opencl";
	case RX_IMPL_VULKAN: return "vulkan";
	}
	return "unknown";
}
