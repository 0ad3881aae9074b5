/* The sweep pass of geodesic_sweep.c (host/geodesic only), no include guard:
 * it is included once per instruction set. */
/* One pass over o (backward: in reverse) of the vertices marked dirty, for a
 * chunk's field uc (nv × SW_LANES floats, 64-byte aligned). A vertex takes
 * the least of its value and every triangle's update (rx_geo_update in
 * float); when some lane drops by more than tol times its new value, its
 * neighbours are marked dirty. Lanes set in fixed (the start balls) keep
 * their values. Returns the number of vertices that changed.
 *
 * Included once per target by geodesic_sweep.c with SW_PASS (the function's
 * name), SW_TARGET (its target attribute), SW_W (floats a vector: 16, 8, 4, 1; SW_LANES / SW_W
 * vectors a vertex), SW_SQRT(p) (the target's square root of the vector at p; correctly rounded on
 * all, so every target gives the same bits) defined: generic vectors are lowered for the target of
 * the function they are written in (wider than the target, their comparisons become scalar code),
 * so the body cannot be an inline function shared by the targets. */
#define SW_N (SW_LANES / SW_W)

SW_TARGET static uint32_t SW_PASS(const struct rx_geo_order *o, uint32_t nv, int backward,
                                  float *restrict ucf, uint8_t *restrict dirty,
                                  const uint16_t *restrict fixed, float tol)
{
	typedef float wf __attribute__((vector_size(4 * SW_W)));
	typedef int32_t wi __attribute__((vector_size(4 * SW_W)));
	wf *uc = (wf *)ucf;
	wi bit[SW_N];
	uint32_t changed = 0;

#define WSEL(m, a, b) ((wf)(((wi)(a) & (m)) | ((wi)(b) & ~(m))))
	for (int l = 0; l < SW_LANES; l++)
		bit[l / SW_W][l % SW_W] = 1 << l;
	for (uint32_t i0 = 0; i0 < nv; i0++) {
		uint32_t i = backward ? nv - 1 - i0 : i0, k = o->vert[i];
		wf old[SW_N], best[SW_N];
		wi ch = {0};

		if (!dirty[k])
			continue;
		dirty[k] = 0;
		for (int s = 0; s < SW_N; s++)
			best[s] = old[s] = uc[(size_t)k * SW_N + s];
		for (uint32_t e = o->off[i]; e < o->off[i + 1]; e++) {
			const struct rx_geo_entry *x = &o->ent[e];
			const wf p = (wf){0} + x->p, q = (wf){0} + x->q, g11 = (wf){0} + x->g11,
			         g22 = (wf){0} + x->g22;
			for (int s = 0; s < SW_N; s++) {
				wf a = uc[(size_t)x->a * SW_N + s], b = uc[(size_t)x->b * SW_N + s];
				wf e1 = a + x->l1, e2 = b + x->l2;
				wi lt = a < b;
				wf edge = WSEL(e1 < e2, e1, e2), m = WSEL(lt, a, b);
				wf w1 = a - m, w2 = b - m, w = w1 + w2;
				/* One of w1, w2 is the lesser value's 0, and its
				 * terms vanish exactly: p w1 + q w2 and g22 w1² −
				 * 2 g12 w1 w2 + g11 w2² − det to the bit (where a
				 * value is infinite, disc is NaN either way). */
				wf bb = WSEL(lt, q, p) * w;
				wf cc = WSEL(lt, g11, g22) * w * w - x->det;
				wf disc = bb * bb - x->qa * cc;
				wf r = (wf)((wi)disc & (disc > 0.0f)), u;
				SW_SQRT(&r);
				u = (bb + r) * x->inv_qa;
				wf v1 = w1 - u, v2 = w2 - u, tri = m + u;
				/* NaN (an infinite value, a degenerate triangle) fails all. */
				wi ok = (disc >= 0.0f) & (x->g22 * v1 - x->g12 * v2 <= 0.0f) &
				        (x->g11 * v2 - x->g12 * v1 <= 0.0f) & (tri < edge);
				wf val = WSEL(ok, tri, edge);
				best[s] = WSEL(val < best[s], val, best[s]);
			}
		}
		for (int s = 0; s < SW_N; s++) {
			if (fixed[k])
				best[s] =
				        WSEL(((bit[s] & (int32_t)fixed[k]) != 0), old[s], best[s]);
			uc[(size_t)k * SW_N + s] = best[s];
			ch |= best[s] < old[s] - tol * best[s];
		}
		for (int l = 1; l < SW_W; l++)
			ch[0] |= ch[l];
		if (ch[0]) {
			changed++;
			for (uint32_t e = o->off[i]; e < o->off[i + 1]; e++) {
				dirty[o->ent[e].a] = 1;
				dirty[o->ent[e].b] = 1;
			}
		}
	}
	return changed;
#undef WSEL
}

#undef SW_N
#undef SW_TARGET
#undef SW_W
#undef SW_PASS
#undef SW_SQRT
