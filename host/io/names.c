#include <string.h>

#include "io/names.h"

/* Order matches enum rx_joint. */
static const char *const joint_names[RX_JOINT_COUNT] = {
        "SpineShoulder", "ShoulderLeft", "ElbowLeft", "WristLeft", "ShoulderRight", "ElbowRight",
        "WristRight",    "SpineBase",    "HipLeft",   "HipRight",  "KneeLeft",      "KneeRight",
};

/* Order matches enum rx_garment_type; NONE has no name. */
static const char *const garment_names[] = {"", "tshirt", "longsleeve", "pants"};
#define GARMENT_COUNT ((int)(sizeof(garment_names) / sizeof(garment_names[0])))

const char *rx_joint_name(enum rx_joint j)
{
	if ((int)j < 0 || j >= RX_JOINT_COUNT)
		return "?";
	return joint_names[j];
}

/* The Kinect v2 joints retex has no use for: a skeleton as the SDK writes
 * it has all 25, and a capture must not be refused for carrying them. */
static const char *const unused_names[] = {
        "SpineMid",  "Neck",         "Head",       "HandLeft",  "HandRight",
        "AnkleLeft", "FootLeft",     "AnkleRight", "FootRight", "HandTipLeft",
        "ThumbLeft", "HandTipRight", "ThumbRight",
};
#define UNUSED_COUNT ((int)(sizeof(unused_names) / sizeof(unused_names[0])))

int rx_joint_lookup(const char *s)
{
	for (int j = 0; j < RX_JOINT_COUNT; j++)
		if (strcmp(s, joint_names[j]) == 0)
			return j;
	for (int j = 0; j < UNUSED_COUNT; j++)
		if (strcmp(s, unused_names[j]) == 0)
			return RX_JOINT_COUNT + j;
	return -1;
}

const char *rx_joint_names_list(void)
{
	return "SpineShoulder, ShoulderLeft, ElbowLeft, WristLeft, ShoulderRight, ElbowRight, "
	       "WristRight, SpineBase, HipLeft, HipRight, KneeLeft, KneeRight; read and "
	       "ignored: SpineMid, Neck, Head, HandLeft, HandRight, AnkleLeft, FootLeft, "
	       "AnkleRight, FootRight, HandTipLeft, ThumbLeft, HandTipRight, ThumbRight";
}

const char *rx_garment_type_name(enum rx_garment_type t)
{
	if ((int)t < 0 || (int)t >= GARMENT_COUNT)
		return "?";
	return garment_names[t];
}

int rx_garment_type_lookup(const char *s)
{
	for (int t = 1; t < GARMENT_COUNT; t++)
		if (strcmp(s, garment_names[t]) == 0)
			return t;
	return -1;
}

const char *rx_garment_type_names_list(void)
{
	return "tshirt, longsleeve, pants";
}

enum rx_status rx_garment_type_parse(struct rx_ctx *ctx, const char *s, enum rx_garment_type *out)
{
	int t = s ? rx_garment_type_lookup(s) : -1;

	if (t < 0)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "garment type \"%s\" unknown (%s)",
		                s ? s : "(null)", rx_garment_type_names_list());
	*out = (enum rx_garment_type)t;
	return RX_OK;
}
