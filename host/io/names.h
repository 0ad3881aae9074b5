/* Internal to host/io: name lookups for the bundle readers, which report
 * unknown names in their own words. */
#ifndef RX_IO_NAMES_H
#define RX_IO_NAMES_H

#include "io/bundle.h"

/* Joint index for a Kinect v2 name (case-sensitive): an enum rx_joint, or
 * RX_JOINT_COUNT .. RX_JOINT_KINECT2_COUNT - 1 for one of the 13 Kinect v2
 * joints retex does not use; -1 for any other name. */
#define RX_JOINT_KINECT2_COUNT 25
int rx_joint_lookup(const char *s);
/* Garment type for a name (case-sensitive), or -1 (also for ""). */
int rx_garment_type_lookup(const char *s);

/* "SpineShoulder, ShoulderLeft, ..." and "tshirt, longsleeve, pants", for
 * error messages. Static strings. */
const char *rx_joint_names_list(void);
const char *rx_garment_type_names_list(void);

#endif
