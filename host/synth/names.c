/* The names of the generator's layouts and poses (synth.h). */
#include <string.h>

#include "synth/synth.h"

static const char *const layout_names[RX_SYNTH_N_LAYOUTS] = {"classic", "along", "beside", "spread",
                                                             "seeded"};
static const char *const pose_names[RX_SYNTH_N_POSES] = {"classic", "varied", "turned"};

const char *rx_synth_layout_name(enum rx_synth_layout l)
{
	return (unsigned)l < RX_SYNTH_N_LAYOUTS ? layout_names[l] : "?";
}

int rx_synth_layout_parse(const char *name, enum rx_synth_layout *l)
{
	for (int i = 0; i < RX_SYNTH_N_LAYOUTS; i++)
		if (name && !strcmp(name, layout_names[i])) {
			*l = (enum rx_synth_layout)i;
			return 0;
		}
	return -1;
}

const char *rx_synth_pose_name(enum rx_synth_pose p)
{
	return (unsigned)p < RX_SYNTH_N_POSES ? pose_names[p] : "?";
}

int rx_synth_pose_parse(const char *name, enum rx_synth_pose *p)
{
	for (int i = 0; i < RX_SYNTH_N_POSES; i++)
		if (name && !strcmp(name, pose_names[i])) {
			*p = (enum rx_synth_pose)i;
			return 0;
		}
	return -1;
}
