/* retex garments push: a garment photo into the Redis catalogue the
 * workers read (docs/scaling.md): HSET KEY ID photo ID:type T [ID:mask M]. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/fs.h"
#include "serve/store.h"
#include "worker/redis.h"

void rx_usage_garments(void)
{
	printf("usage: retex garments push --redis URL PHOTO --type T --id ID [--mask F]\n"
	       "                           [--key retex:garments]\n"
	       "\n"
	       "Checks that PHOTO (PNG or JPEG, with its optional 8-bit mask) makes a garment of\n"
	       "type T (tshirt, longsleeve, pants), then stores it in the hash --key: field ID\n"
	       "the photo's bytes, ID:type, ID:mask. ID is 1 to 64 of A-Z a-z 0-9 _ -. Workers\n"
	       "cache a garment by its ID: give a changed photo a new ID.\n");
}

int rx_cmd_garments(struct rx_ctx *ctx, int argc, char **argv)
{
	const char *url = NULL, *photo = NULL, *type = NULL, *id = NULL, *mask = NULL;
	const char *key = "retex:garments";
	void *pb = NULL, *mb = NULL;
	size_t np = 0, nm = 0;
	struct rx_blob pblob = {0}, mblob = {0};
	struct rx_item *it = NULL;
	struct rx_redis r = {0};
	redisReply *rep = NULL;
	char tkey[80], mkey[80];
	enum rx_status st;
	int rc = 1;

	if (argc < 2 || strcmp(argv[1], "push"))
		return rx_cli_usage_error("garments", "the one action is push");
	for (int i = 2; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (a[0] != '-' && !photo) {
			photo = a;
			continue;
		}
		if (!v)
			return rx_cli_usage_error("garments", "%s needs a value", a);
		i++;
		if (!strcmp(a, "--redis"))
			url = v;
		else if (!strcmp(a, "--type"))
			type = v;
		else if (!strcmp(a, "--id"))
			id = v;
		else if (!strcmp(a, "--mask"))
			mask = v;
		else if (!strcmp(a, "--key"))
			key = v;
		else
			return rx_cli_usage_error("garments", "bad option or value: %s %s", a, v);
	}
	if (!url || !photo || !type || !id)
		return rx_cli_usage_error("garments",
		                          "--redis, PHOTO, --type and --id are required");
	if (!rx_store_id_ok(id))
		return rx_cli_usage_error("garments", "--id: 1 to 64 of A-Z a-z 0-9 _ -");
	if (rx_cli_parse_only)
		return 0;
	if ((st = rx_redis_init(ctx, &r, url, 10000)) != RX_OK ||
	    (st = rx_fs_read(ctx, photo, 256u << 20, &pb, &np)) != RX_OK ||
	    (mask && (st = rx_fs_read(ctx, mask, 256u << 20, &mb, &nm)) != RX_OK))
		goto fail;
	pblob.data = pb, pblob.size = np;
	mblob.data = mb, mblob.size = nm;
	/* What a worker will make of it, here first: a bad photo is this
	 * command's error rather than every job's. */
	if ((st = rx_item_from_photo(ctx, &pblob, type, mask ? &mblob : NULL, &it)) != RX_OK) {
		rx_ctx_prefix_error(ctx, "%s: ", photo);
		goto fail;
	}
	if ((st = rx_redis_connect(ctx, &r)) != RX_OK)
		goto fail;
	snprintf(tkey, sizeof(tkey), "%s:type", id);
	snprintf(mkey, sizeof(mkey), "%s:mask", id);
	rep = mask ? rx_redis_cmd(&r, "HSET %s %s %b %s %s %s %b", key, id, pb, np, tkey, type,
	                          mkey, mb, nm)
	           : rx_redis_cmd(&r, "HSET %s %s %b %s %s", key, id, pb, np, tkey, type);
	if (rep && rep->type != REDIS_REPLY_ERROR && !mask) {
		freeReplyObject(rep);
		rep = rx_redis_cmd(&r, "HDEL %s %s", key, mkey);
	}
	if (!rep || rep->type == REDIS_REPLY_ERROR) {
		fprintf(stderr, "retex: error: HSET %s: %s\n", key,
		        rep ? rep->str : "connection lost");
		goto out;
	}
	printf("retex garments: %s (%s, %zu bytes%s) -> %s\n", id, rx_item_type(it), np,
	       mask ? ", with its mask" : "", key);
	rc = 0;
	goto out;
fail:
	rc = rx_cli_fail(ctx, st);
out:
	freeReplyObject(rep);
	rx_item_destroy(it);
	rx_redis_close(&r);
	free(pb);
	free(mb);
	return rc;
}
