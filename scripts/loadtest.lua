-- wrk script for scripts/loadtest.sh: POST /v1/tryon with a multipart body
-- built from the scene's files (RETEX_SCENE) and one garment id (RETEX_GARMENT).
-- Counts the answers by status, and the 503s that carry Retry-After.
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

-- Per thread (each has its own Lua state); done() sums them.
codes = {}
retry_after = 0
local threads = {}

function setup(thread)
	table.insert(threads, thread)
end

function response(status, headers, body)
	codes[status] = (codes[status] or 0) + 1
	if status == 503 and (headers["Retry-After"] or headers["retry-after"]) then
		retry_after = retry_after + 1
	end
end

function done(summary, latency, requests)
	local total, ra = {}, 0
	for _, t in ipairs(threads) do
		for k, v in pairs(t:get("codes")) do
			total[k] = (total[k] or 0) + v
		end
		ra = ra + t:get("retry_after")
	end
	local list = {}
	for k, v in pairs(total) do
		table.insert(list, string.format("%d:%d", k, v))
	end
	table.sort(list)
	io.write(string.format("loadtest: requests %d, errors connect %d read %d write %d timeout %d status %d;",
		summary.requests, summary.errors.connect, summary.errors.read, summary.errors.write,
		summary.errors.timeout, summary.errors.status))
	io.write(string.format(" p50 %.1f ms, p99 %.1f ms; codes %s; 503 with Retry-After %d of %d\n",
		latency:percentile(50) / 1000, latency:percentile(99) / 1000,
		table.concat(list, " "), ra, total[503] or 0))
end
