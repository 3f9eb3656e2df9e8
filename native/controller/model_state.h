/* State of the native CTC / GPC / RGPC controllers (see model.c). */
#ifndef ORTHOGLIDE_CONTROLLER_MODEL_STATE_H
#define ORTHOGLIDE_CONTROLLER_MODEL_STATE_H

#include "computed_torque.h"

struct ModelState {
    int ready;                /* built by model_initialize */
    ctc_controller law;       /* inner loop + three RST axes */
    double committed[3];      /* forces of the last committed sample [N] */
};

/* The fields of its FMU state (fmu_support.state_format.LAYOUTS["controller"]): whether the first
 * sample was committed, the three axes' histories (their lengths follow from the design) and u(t-1).
 * The design and the inner-loop model are rebuilt from the parameters; `committed` is not read. */
#define STATE_FIELD_started(m) (&(m)->s.law.started)
#define STATE_FIELD_y_hist_1(m) ((m)->s.law.axes[0].y_hist)
#define STATE_COUNT_y_hist_1(m) ((m)->s.law.axes[0].n_y)
#define STATE_FIELD_du_hist_1(m) ((m)->s.law.axes[0].du_hist)
#define STATE_COUNT_du_hist_1(m) ((m)->s.law.axes[0].n_du)
#define STATE_FIELD_r_hist_1(m) ((m)->s.law.axes[0].r_hist)
#define STATE_COUNT_r_hist_1(m) ((m)->s.law.axes[0].n_r)
#define STATE_FIELD_u_1(m) (&(m)->s.law.axes[0].u)
#define STATE_FIELD_y_hist_2(m) ((m)->s.law.axes[1].y_hist)
#define STATE_COUNT_y_hist_2(m) ((m)->s.law.axes[1].n_y)
#define STATE_FIELD_du_hist_2(m) ((m)->s.law.axes[1].du_hist)
#define STATE_COUNT_du_hist_2(m) ((m)->s.law.axes[1].n_du)
#define STATE_FIELD_r_hist_2(m) ((m)->s.law.axes[1].r_hist)
#define STATE_COUNT_r_hist_2(m) ((m)->s.law.axes[1].n_r)
#define STATE_FIELD_u_2(m) (&(m)->s.law.axes[1].u)
#define STATE_FIELD_y_hist_3(m) ((m)->s.law.axes[2].y_hist)
#define STATE_COUNT_y_hist_3(m) ((m)->s.law.axes[2].n_y)
#define STATE_FIELD_du_hist_3(m) ((m)->s.law.axes[2].du_hist)
#define STATE_COUNT_du_hist_3(m) ((m)->s.law.axes[2].n_du)
#define STATE_FIELD_r_hist_3(m) ((m)->s.law.axes[2].r_hist)
#define STATE_COUNT_r_hist_3(m) ((m)->s.law.axes[2].n_r)
#define STATE_FIELD_u_3(m) (&(m)->s.law.axes[2].u)

#endif
