/* A body on a spring, pulled by a spring to another body: the test model of tests/interop.

   m x'' = -k x + c (x_other - x) + F,   F = drive when mode == 2 ("pushed"), else 0,
   solved exactly over each communication step with x_other held (a harmonic oscillator
   about its equilibrium; free flight when k + c = 0). Written once, exposed through the
   FMI 1.0, 2.0 and 3.0 co-simulation APIs by fmi1.c, fmi2.c, fmi3.c. Every FMI type:

   Real     0 x (output, m)          1 v (output, m/s)        2 x_other (input, m)
            3 mass (parameter, kg)   4 stiffness (N/m)        5 coupling (N/m)
            6 x0 (parameter, m)      7 drive (parameter, N)
            8 omega (calculatedParameter, rad/s) = sqrt((k + c) / m)
   Integer  0 steps (output)         1 phase (output) = 1 + (steps / period) % 2
            2 period (parameter)     3 mode_seen (output) = mode
            5 next_step (output) = steps + 1
   Enum     4 mode (input; 1 free, 2 pushed)
   Boolean  0 enabled (parameter)    1 moving (output) = v != 0   2 hold (input)
   String   0 label (parameter)      1 label_out (output) = tag_in if set, else label
            2 tag_in (input)
   The state is one plain struct, so FMU states are copies and serialise as its bytes. */
#ifndef BODY_H
#define BODY_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define BODY_TEXT 64

typedef struct {
    double x, v, x_other, mass, stiffness, coupling, x0, drive;
    int steps, period, mode, enabled, hold;
    char label[BODY_TEXT], tag_in[BODY_TEXT], message[160];
} BodyState;

static void body_defaults(BodyState *s) {
    memset(s, 0, sizeof *s);
    s->mass = 1.0; s->stiffness = 1.0; s->period = 10; s->mode = 1; s->enabled = 1;
    strcpy(s->label, "body");
}

static void body_start(BodyState *s) { s->x = s->x0; s->v = 0.0; s->steps = 0; }

static double body_omega(const BodyState *s) { return sqrt((s->stiffness + s->coupling) / s->mass); }

/* 0 ok, 3 error (message in s->message) */
static int body_check(BodyState *s) {
    if (!(s->mass > 0)) { strcpy(s->message, "mass must be positive"); return 3; }
    if (s->period < 1) { strcpy(s->message, "period must be at least 1"); return 3; }
    return 0;
}

static void body_step(BodyState *s, double h) {
    s->steps++;
    if (!s->enabled || s->hold) { s->v = 0.0; return; }
    double f = s->coupling * s->x_other + (s->mode == 2 ? s->drive : 0.0);
    double w2 = (s->stiffness + s->coupling) / s->mass;
    if (w2 > 0) {
        double w = sqrt(w2), xe = f / (s->mass * w2), c = cos(w * h), sn = sin(w * h);
        double x = xe + (s->x - xe) * c + s->v / w * sn;
        s->v = -(s->x - xe) * w * sn + s->v * c;
        s->x = x;
    } else {
        double a = f / s->mass;
        s->x += s->v * h + 0.5 * a * h * h;
        s->v += a * h;
    }
}

static int body_get_real(const BodyState *s, unsigned vr, double *out) {
    switch (vr) {
    case 0: *out = s->x; return 0;        case 1: *out = s->v; return 0;
    case 2: *out = s->x_other; return 0;  case 3: *out = s->mass; return 0;
    case 4: *out = s->stiffness; return 0; case 5: *out = s->coupling; return 0;
    case 6: *out = s->x0; return 0;       case 7: *out = s->drive; return 0;
    case 8: *out = body_omega(s); return 0;
    }
    return 3;
}

static int body_set_real(BodyState *s, unsigned vr, double value) {
    switch (vr) {
    case 2: s->x_other = value; return 0; case 3: s->mass = value; return 0;
    case 4: s->stiffness = value; return 0; case 5: s->coupling = value; return 0;
    case 6: s->x0 = value; return 0;      case 7: s->drive = value; return 0;
    }
    strcpy(s->message, "this Real variable cannot be set");
    return 3;
}

static int body_get_integer(const BodyState *s, unsigned vr, long long *out) {
    switch (vr) {
    case 0: *out = s->steps; return 0;
    case 1: *out = 1 + (s->steps / s->period) % 2; return 0;
    case 2: *out = s->period; return 0;
    case 3: *out = s->mode; return 0;
    case 4: *out = s->mode; return 0;
    case 5: *out = s->steps + 1; return 0;
    }
    return 3;
}

static int body_set_integer(BodyState *s, unsigned vr, long long value) {
    if (vr == 2) { s->period = (int)value; return 0; }
    if (vr == 4) {
        if (value != 1 && value != 2) { strcpy(s->message, "mode must be 1 (free) or 2 (pushed)"); return 3; }
        s->mode = (int)value; return 0;
    }
    strcpy(s->message, "this Integer variable cannot be set");
    return 3;
}

static int body_get_boolean(const BodyState *s, unsigned vr, int *out) {
    switch (vr) {
    case 0: *out = s->enabled; return 0; case 1: *out = s->v != 0.0; return 0;
    case 2: *out = s->hold; return 0;
    }
    return 3;
}

static int body_set_boolean(BodyState *s, unsigned vr, int value) {
    if (vr == 0) { s->enabled = value != 0; return 0; }
    if (vr == 2) { s->hold = value != 0; return 0; }
    strcpy(s->message, "this Boolean variable cannot be set");
    return 3;
}

static int body_get_string(const BodyState *s, unsigned vr, const char **out) {
    switch (vr) {
    case 0: *out = s->label; return 0;
    case 1: *out = s->tag_in[0] ? s->tag_in : s->label; return 0;
    case 2: *out = s->tag_in; return 0;
    }
    return 3;
}

static int body_set_string(BodyState *s, unsigned vr, const char *value) {
    char *target = vr == 0 ? s->label : vr == 2 ? s->tag_in : NULL;
    if (!target) { strcpy(s->message, "this String variable cannot be set"); return 3; }
    strncpy(target, value ? value : "", BODY_TEXT - 1);
    target[BODY_TEXT - 1] = 0;
    return 0;
}

#endif
