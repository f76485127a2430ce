/* The scalar type of the node's hot path for C and C++ (issue 17 item 2): emb_real unless the build
 * defines EMB_REAL_FLOAT (the cortex-m4 and float32 presets), then float. C code (the supervisor's
 * decision core as SPIN's pan.c calls it) sees emb_real; C++ sees emb::Real (real.hpp).
 * EMB_R(x) is a literal of the hot path, rounded once to emb_real. */
#ifndef EMB_CONTROLLER_REAL_H
#define EMB_CONTROLLER_REAL_H

#ifdef EMB_REAL_FLOAT
typedef float emb_real;
#else
typedef double emb_real;
#endif

#define EMB_R(x) ((emb_real)(x))

#endif
