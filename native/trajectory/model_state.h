/* State of the native TrajectoryGenerator (see model.c). */
#ifndef ORTHOGLIDE_TRAJECTORY_MODEL_STATE_H
#define ORTHOGLIDE_TRAJECTORY_MODEL_STATE_H

#include "robot.h"
#include "trajectory_path.h"

struct ModelState {
    int ready;            /* built by model_initialize */
    traj_path path;       /* the figure */
    OgRobot robot;           /* nominal model of the IGM and of the feasibility check */
    long index;           /* k: the outputs are those of t = k Te */
};

/* The fields of its FMU state (fmu_support.state_format.LAYOUTS["trajectory"]): the figure and the
 * robot are rebuilt from the parameters. */
#define STATE_FIELD_index(m) (&(m)->s.index)

#endif
