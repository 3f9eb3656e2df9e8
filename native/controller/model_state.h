/* State of the native CTC / GPC / RGPC controllers (see model.c). */
#ifndef ORTHOGLIDE_CONTROLLER_MODEL_STATE_H
#define ORTHOGLIDE_CONTROLLER_MODEL_STATE_H

#include "computed_torque.h"

struct ModelState {
    int ready;                /* built by model_initialize */
    ctc_controller law;       /* inner loop + three RST axes */
    double committed[3];      /* forces of the last committed sample [N] */
};

#endif
