/* The sweep pass of geodesic_sweep.c (host/geodesic only), no include guard:
 * it is included once per instruction set. */
/* One pass over o (backward: in reverse) of the vertices marked dirty, for a
 * chunk's field uc (nv × SW_LANES, 64-byte aligned). A vertex takes the least
 * of its value and every triangle's update (rx_geo_update in float); when
 * some lane drops by more than tol times its new value, its neighbours are
 * marked dirty. Lanes set in fixed (the start balls) keep their values.
 * Returns the number of vertices that changed.
 *
 * Included once per target by geodesic_sweep.c with SW_PASS (the function's
 * name) and SW_SQRT (the target's vector square root; correctly rounded on
 * all, so every target gives the same bits) defined: the generic vectors are
 * lowered for the target of the function they are written in, so the body
 * cannot be an inline function shared by the targets. */
static uint32_t SW_PASS(const struct rx_geo_order *o, uint32_t nv, int backward, vf *restrict uc,
                        uint8_t *restrict dirty, const uint16_t *restrict fixed, float tol)
{
	vi bit;
	uint32_t changed = 0;

	for (int l = 0; l < SW_LANES; l++)
		bit[l] = 1 << l;
	for (uint32_t i0 = 0; i0 < nv; i0++) {
		uint32_t i = backward ? nv - 1 - i0 : i0, k = o->vert[i];
		vf old, best;
		vi ch;

		if (!dirty[k])
			continue;
		dirty[k] = 0;
		best = old = uc[k];
		for (uint32_t e = o->off[i]; e < o->off[i + 1]; e++) {
			const struct rx_geo_entry *x = &o->ent[e];
			vf a = uc[x->a], b = uc[x->b], e1 = a + x->l1, e2 = b + x->l2;
			vf edge = SEL(e1 < e2, e1, e2), m = SEL(a < b, a, b);
			vf w1 = a - m, w2 = b - m;
			vf bb = x->p * w1 + x->q * w2;
			vf cc = x->g22 * w1 * w1 - 2.0f * x->g12 * w1 * w2 + x->g11 * w2 * w2 -
			        x->det;
			vf disc = bb * bb - x->qa * cc;
			vf r = (vf)((vi)disc & (disc > 0.0f)), u;
			SW_SQRT(&r);
			u = (bb + r) * x->inv_qa;
			vf v1 = w1 - u, v2 = w2 - u, tri = m + u;
			/* NaN (an infinite value, a degenerate triangle) fails all. */
			vi ok = (disc >= 0.0f) & (x->g22 * v1 - x->g12 * v2 <= 0.0f) &
			        (x->g11 * v2 - x->g12 * v1 <= 0.0f) & (tri < edge);
			vf val = SEL(ok, tri, edge);
			best = SEL(val < best, val, best);
		}
		if (fixed[k])
			best = SEL(((bit & (int32_t)fixed[k]) != 0), old, best);
		uc[k] = best;
		ch = best < old - tol * best;
		for (int l = 1; l < SW_LANES; l++)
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
}

#undef SW_PASS
#undef SW_SQRT
