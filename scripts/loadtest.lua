-- wrk script for scripts/loadtest.sh: POST /v1/tryon with a multipart body
-- built from the scene's files (RETEX_SCENE) and one garment id (RETEX_GARMENT).
local dir = os.getenv("RETEX_SCENE")
local garment = os.getenv("RETEX_GARMENT") or "g"
local boundary = "retexloadtestboundary"

local function file(name)
	local f = assert(io.open(dir .. "/" .. name, "rb"))
	local s = f:read("*a")
	f:close()
	return s
end

local function part(name, data)
	return "--" .. boundary .. "\r\nContent-Disposition: form-data; name=\"" .. name ..
		"\"; filename=\"f\"\r\n\r\n" .. data .. "\r\n"
end

wrk.method = "POST"
wrk.path = "/v1/tryon"
wrk.headers["Content-Type"] = "multipart/form-data; boundary=" .. boundary
wrk.body = part("color", file("color.png")) .. part("depth", file("depth.png")) ..
	part("ir", file("ir.png")) .. part("mask", file("mask.png")) ..
	part("garment", garment) .. "--" .. boundary .. "--\r\n"

local codes = {}
function response(status, headers, body)
	codes[status] = (codes[status] or 0) + 1
end

function done(summary, latency, requests)
	local s = string.format("loadtest: requests %d, errors connect %d read %d timeout %d status %d;",
		summary.requests, summary.errors.connect, summary.errors.read,
		summary.errors.timeout, summary.errors.status)
	io.write(s, string.format(" p50 %.1f ms, p99 %.1f ms\n",
		latency:percentile(50) / 1000, latency:percentile(99) / 1000))
end
