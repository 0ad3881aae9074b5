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
 * all, so every target gives the same bits) defined, and where the target has them SW_MIN(a, b)
 * (its min instruction: a < b ? a : b, the select's bits in one operation) and SW_ANY(c) (whether
 * a lane of the mask c is set): generic vectors are lowered for the target of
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
#ifndef SW_MIN
#define SW_MIN(a, b) WSEL((a) < (b), (a), (b))
#endif
	for (int l = 0; l < SW_LANES; l++)
		bit[l / SW_W][l % SW_W] = 1 << l;
	for (uint32_t i0 = 0; i0 < nv; i0++) {
		uint32_t i = backward ? nv - 1 - i0 : i0, k = o->vert[i];
		wf old[SW_N], best[SW_N];
		wi ch = {0};

		/* Ahead of the visits, which skip clean vertices where the
		 * hardware's prefetchers lose the stream: the corner entries
		 * of the vertex 8 places on, the field lines read by the one
		 * 4 places on (its entries fetched 4 vertices ago), each if
		 * it is dirty now. */
		if (i0 + 8 < nv) {
			uint32_t i8 = backward ? i - 8 : i + 8;
			if (dirty[o->vert[i8]]) {
				const char *pe = (const char *)&o->ent[o->off[i8]];
				for (int l = 0; l < 5; l++)
					__builtin_prefetch(pe + 64 * l, 0, 0);
			}
		}
		if (i0 + 4 < nv) {
			uint32_t i4 = backward ? i - 4 : i + 4;
			if (dirty[o->vert[i4]])
				for (uint32_t e = o->off[i4]; e < o->off[i4 + 1]; e++) {
					__builtin_prefetch(&uc[(size_t)o->ent[e].a * SW_N], 0, 3);
					__builtin_prefetch(&uc[(size_t)o->ent[e].b * SW_N], 0, 3);
				}
		}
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
				wf edge = SW_MIN(e1, e2), m = SW_MIN(a, b);
				wf w1 = a - m, w2 = b - m, w = w1 + w2;
				/* One of w1, w2 is the lesser value's 0, and its
				 * terms vanish exactly: p w1 + q w2 and g22 w1² −
				 * 2 g12 w1 w2 + g11 w2² − det to the bit (where a
				 * value is infinite, disc is NaN either way). */
				wf bb = WSEL(lt, q, p) * w;
				wf cc = WSEL(lt, g11, g22) * w * w - x->det;
				wf disc = bb * bb - x->qa * cc, r = disc, u;
				/* NaN where disc < 0: then u, v1, v2 and tri are NaN
				 * and fail every test below, as disc ≥ 0 would. */
				SW_SQRT(&r);
				u = (bb + r) * x->inv_qa;
				wf v1 = w1 - u, v2 = w2 - u, tri = m + u;
				/* NaN (an infinite value, a degenerate triangle) fails
				 * both; where it passes, min(tri, edge) is the planar
				 * front's value when it is below the edges' (tri <
				 * edge), else the edges'. */
				wi ok = (x->g22 * v1 - x->g12 * v2 <= 0.0f) &
				        (x->g11 * v2 - x->g12 * v1 <= 0.0f);
				wf val = WSEL(ok, SW_MIN(tri, edge), edge);
				best[s] = SW_MIN(val, best[s]);
			}
		}
		for (int s = 0; s < SW_N; s++) {
			if (fixed[k])
				best[s] =
				        WSEL(((bit[s] & (int32_t)fixed[k]) != 0), old[s], best[s]);
			uc[(size_t)k * SW_N + s] = best[s];
			ch |= best[s] < old[s] - tol * best[s];
		}
		/* Whether some lane changed: the target's sign-bit mask
		 * where it has one (SW_ANY), else lane by lane. */
#ifdef SW_ANY
		int any = SW_ANY(ch);
#else
		int any = 0;
		for (int l = 0; l < SW_W; l++)
			any |= ch[l];
#endif
		if (any) {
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
#undef SW_MIN
#undef SW_ANY
