/* State of the trivial pass-through model (see model.c): none. */
#ifndef ORTHOGLIDE_PASSTHROUGH_MODEL_STATE_H
#define ORTHOGLIDE_PASSTHROUGH_MODEL_STATE_H

struct ModelState {
    int evaluations; /* how often the outputs were written (keeps the struct non-empty) */
};

/* no fields in its FMU state (fmu_support.state_format.LAYOUTS["passthrough"]) */

#endif
