/*
 * CVODE reference harness for the "paper" model of the hydro-gas unit
 * (docs/physics.md sections 2-4), used to benchmark and cross-check the Rust core.
 *
 * State y = [P1, P2, X, V]; imposed motion s(t) = A sin(w t), Z = -s.
 * The orifice law is regularised (r = 1 Pa) so that Q is smooth at zero pressure
 * drop; without that dQ/ddp is infinite there and Newton stalls at every reversal.
 *
 * Prints one JSON line on stdout; on any CVODE failure writes to stderr, exits 2.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

/* BMR defaults (docs/physics.md sec. 4), SI. */
static const double A_o = 2.37583e-5, N_ORIF = 1, C_d = 0.65, RHO = 870, BETA = 1.3e9;
static const double A_p = 0.007697, A_r = 0.005026, M_p = 2.248, C_v = 0.25;
static const double A_f = 0.003216, M_f = 1.316, F_f = 0.3;
static const double P_o = 10e6, V_o = 0.001351, KAPPA = 1.35;
static const double V_1 = 0.000520, V_2 = 0.001039, G = 9.81, R_REG = 1.0;

typedef struct { double amp, w; } Drive;

/* Quantities shared by the right-hand side, its Jacobian and the force. */
typedef struct {
    double zd, zdd, q, dq, d1, d2, n2, pn, dpn;
} Terms;

static void terms(const Drive *d, double t, const double *y, Terms *o)
{
    const double a1 = A_p - A_r, a2 = A_p, k = N_ORIF * C_d * A_o * sqrt(2.0 / RHO);
    double sn = sin(d->w * t), cs = cos(d->w * t);
    double z = -d->amp * sn;
    o->zd = -d->amp * d->w * cs;
    o->zdd = d->amp * d->w * d->w * sn;

    double dp = y[1] - y[0], s = dp * dp + R_REG * R_REG, s4 = sqrt(sqrt(s));
    o->q = k * dp / s4;
    o->dq = k * (0.5 * dp * dp + R_REG * R_REG) / (s * s4);

    o->d1 = V_1 + a1 * z;
    o->d2 = V_2 - a2 * z + A_f * y[2];
    o->n2 = a2 * o->zd - o->q - A_f * y[3];
    double vn = V_o - A_f * y[2];
    o->pn = P_o * pow(V_o / vn, KAPPA);
    o->dpn = KAPPA * o->pn * A_f / vn;
}

static int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void *ud)
{
    const double *y = N_VGetArrayPointer(yv);
    double *f = N_VGetArrayPointer(ydot);
    Terms m;
    /* A non-physical trial state (a chamber or the gas volume emptied) is a
     * recoverable failure: CVODE then retries with a smaller step. */
    if (V_o - A_f * y[2] <= 0.0) return 1;
    terms(ud, t, y, &m);
    if (m.d1 <= 0.0 || m.d2 <= 0.0) return 1;
    f[0] = BETA * (m.q - (A_p - A_r) * m.zd) / m.d1;
    f[1] = BETA * m.n2 / m.d2;
    f[2] = y[3];
    f[3] = ((y[1] - m.pn) * A_f - M_f * G - F_f * y[3]) / M_f;
    return 0;
}

/* Analytic J = df/dy, filled into a column-major 4x4 array. */
static void jac_fill(const Drive *d, double t, const double *y, double J[4][4])
{
    Terms m;
    terms(d, t, y, &m);
    memset(J, 0, 16 * sizeof(double));
    /* J[col][row] */
    J[0][0] = -BETA * m.dq / m.d1;
    J[1][0] = BETA * m.dq / m.d1;
    J[0][1] = BETA * m.dq / m.d2;
    J[1][1] = -BETA * m.dq / m.d2;
    J[2][1] = -BETA * m.n2 * A_f / (m.d2 * m.d2); /* the floating piston grows V2 */
    J[3][1] = -BETA * A_f / m.d2;
    J[3][2] = 1.0;
    J[1][3] = A_f / M_f;
    J[2][3] = -A_f * m.dpn / M_f;
    J[3][3] = -F_f / M_f;
}

static int jac(sunrealtype t, N_Vector yv, N_Vector fy, SUNMatrix Jm, void *ud,
               N_Vector t1, N_Vector t2, N_Vector t3)
{
    (void)fy; (void)t1; (void)t2; (void)t3;
    double J[4][4];
    jac_fill(ud, t, N_VGetArrayPointer(yv), J);
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) SM_ELEMENT_D(Jm, r, c) = J[c][r];
    return 0;
}

static double force(const Drive *d, double t, const double *y)
{
    Terms m;
    terms(d, t, y, &m);
    return -(y[1] * A_p - y[0] * (A_p - A_r) + C_v * m.zd + M_p * m.zdd);
}

/* Compare the analytic Jacobian with central differences at a few states away
 * from equilibrium, including pressure drops near r where the regularisation acts. */
static int check_jacobian(const Drive *d)
{
    const double p0 = P_o + M_f * G / A_f;
    const double states[][5] = { /* t, P1, P2, X, V */
        {0.10, p0 - 2e5, p0 + 1e5, 0.004, 0.3},
        {0.37, p0 + 8e5, p0 - 3e5, -0.02, -0.8},
        {0.55, p0, p0 + 20.0, 0.01, 0.05},
        {0.81, 2e5, 3e6, 0.03, 1.2},
        {0.20, 1000.0, 1000.5, 0.0, 0.0}, /* |dp| < r, low P so rounding stays small */
    };
    const int ns = sizeof states / sizeof states[0];
    double worst = 0.0;
    SUNContext ctx;
    if (SUNContext_Create(NULL, &ctx)) return 2;
    N_Vector yv = N_VNew_Serial(4, ctx), fp = N_VNew_Serial(4, ctx), fm = N_VNew_Serial(4, ctx);
    double *y = N_VGetArrayPointer(yv);
    for (int s = 0; s < ns; s++) {
        double t = states[s][0], J[4][4];
        memcpy(y, &states[s][1], 4 * sizeof(double));
        jac_fill(d, t, y, J);
        /* Each step is small against the scale on which f bends: the pressure
         * drop (or r) for P, the chamber and gas lengths (~0.3 m) for X. f is
         * linear in V, so there only rounding matters and a large step is best. */
        double dp = fabs(y[1] - y[0]);
        double h[4] = {1e-3 * fmax(dp, R_REG), 1e-3 * fmax(dp, R_REG), 1e-5, 1e-2};
        for (int c = 0; c < 4; c++) {
            double y0 = y[c];
            y[c] = y0 + h[c];
            if (rhs(t, yv, fp, (void *)d)) return 2;
            y[c] = y0 - h[c];
            if (rhs(t, yv, fm, (void *)d)) return 2;
            y[c] = y0;
            for (int r = 0; r < 4; r++) {
                double fd = (N_VGetArrayPointer(fp)[r] - N_VGetArrayPointer(fm)[r]) / (2 * h[c]);
                double den = fmax(fabs(J[c][r]), fabs(fd));
                if (den > 0.0) worst = fmax(worst, fabs(J[c][r] - fd) / den);
            }
        }
    }
    N_VDestroy(yv); N_VDestroy(fp); N_VDestroy(fm);
    SUNContext_Free(&ctx);
    printf("{\"jacobian_max_rel_error\": %.3e, \"states\": %d}\n", worst, ns);
    return worst < 1e-5 ? 0 : 1;
}

static void die(const char *what, int flag)
{
    fprintf(stderr, "harness: %s failed (flag %d)\n", what, flag);
    exit(2);
}

static void usage(void)
{
    fprintf(stderr, "usage: harness --frequency F --amplitude A_m --cycles N "
                    "--points-per-cycle M --rtol R [--repeat K] [--output FILE.csv] "
                    "[--check-jacobian]\n"
                    "defaults: 2 Hz, 0.025 m, 5 cycles, 720 points, rtol 1e-6, 1 repeat\n");
    exit(64);
}

int main(int argc, char **argv)
{
    double freq = 2.0, amp = 0.025, rtol = 1e-6;
    long cycles = 5, ppc = 720, repeat = 1;
    const char *out = NULL;
    int check = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--check-jacobian")) { check = 1; continue; }
        if (!v) usage();
        char *end;
        if (!strcmp(a, "--output")) { out = v; i++; continue; }
        double x = strtod(v, &end);
        if (*end || end == v) usage();
        if (!strcmp(a, "--frequency")) freq = x;
        else if (!strcmp(a, "--amplitude")) amp = x;
        else if (!strcmp(a, "--rtol")) rtol = x;
        else if (x != floor(x)) usage(); /* the counts below must be whole */
        else if (!strcmp(a, "--cycles")) cycles = (long)x;
        else if (!strcmp(a, "--points-per-cycle")) ppc = (long)x;
        else if (!strcmp(a, "--repeat")) repeat = (long)x;
        else usage();
        i++;
    }
    if (!(freq > 0) || !(amp >= 0) || !(rtol > 0) || cycles < 1 || ppc < 1 || repeat < 1) usage();

    Drive drive = {amp, 2.0 * M_PI * freq};
    if (check) return check_jacobian(&drive);

    SUNContext ctx;
    int flag;
    if ((flag = SUNContext_Create(NULL, &ctx))) die("SUNContext_Create", flag);
    N_Vector y = N_VNew_Serial(4, ctx), y0 = N_VNew_Serial(4, ctx), atol = N_VNew_Serial(4, ctx);
    const double p0 = P_o + M_f * G / A_f;
    /* Floating-piston travel scales with the rod displacement it absorbs. */
    const double xs = (A_r / A_f) * fmax(amp, 1e-3);
    double *yi = N_VGetArrayPointer(y0), *at = N_VGetArrayPointer(atol);
    yi[0] = p0; yi[1] = p0; yi[2] = 0.0; yi[3] = 0.0;
    at[0] = rtol * P_o; at[1] = rtol * P_o; at[2] = rtol * xs; at[3] = rtol * xs * drive.w;

    void *cv = CVodeCreate(CV_BDF, ctx);
    if (!cv) die("CVodeCreate", -1);
    SUNMatrix A = SUNDenseMatrix(4, 4, ctx);
    SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
    if ((flag = CVodeInit(cv, rhs, 0.0, y0))) die("CVodeInit", flag);
    if ((flag = CVodeSVtolerances(cv, rtol, atol))) die("CVodeSVtolerances", flag);
    if ((flag = CVodeSetUserData(cv, &drive))) die("CVodeSetUserData", flag);
    if ((flag = CVodeSetLinearSolver(cv, LS, A))) die("CVodeSetLinearSolver", flag);
    if ((flag = CVodeSetJacFn(cv, jac))) die("CVodeSetJacFn", flag);
    if ((flag = CVodeSetMaxNumSteps(cv, 1000000))) die("CVodeSetMaxNumSteps", flag);

    const long ns = cycles * ppc + 1;
    double *rec = malloc((size_t)ns * 5 * sizeof(double)); /* t, P1, P2, X, V */
    if (!rec) die("malloc", -1);
    double best = INFINITY;
    int qmax = 0;
    for (long r = 0; r < repeat; r++) {
        if ((flag = CVodeReInit(cv, 0.0, y0))) die("CVodeReInit", flag);
        N_VScale(1.0, y0, y);
        const double *yp = N_VGetArrayPointer(y);
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        memcpy(rec, (double[]){0.0, yp[0], yp[1], yp[2], yp[3]}, 5 * sizeof(double));
        double t = 0.0;
        for (long k = 1; k < ns; k++) {
            double tout = (double)k / (freq * (double)ppc);
            if ((flag = CVode(cv, tout, y, &t, CV_NORMAL)) < 0) die("CVode", flag);
            double *row = rec + 5 * k;
            row[0] = tout; row[1] = yp[0]; row[2] = yp[1]; row[3] = yp[2]; row[4] = yp[3];
            /* CVODE reports no maximum order, so sample the last step's order. */
            int q;
            CVodeGetLastOrder(cv, &q);
            if (q > qmax) qmax = q;
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double sec = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
        if (sec < best) best = sec;
    }

    long nst, nfe, nje, nsetups;
    CVodeGetNumSteps(cv, &nst);
    CVodeGetNumRhsEvals(cv, &nfe);
    CVodeGetNumJacEvals(cv, &nje);
    CVodeGetNumLinSolvSetups(cv, &nsetups);

    if (out) {
        FILE *fp = fopen(out, "w");
        if (!fp) { perror(out); return 2; }
        fprintf(fp, "time,force,p1,p2,x_float\n");
        for (long k = 0; k < ns; k++) {
            const double *row = rec + 5 * k;
            fprintf(fp, "%.17g,%.17g,%.17g,%.17g,%.17g\n", row[0],
                    force(&drive, row[0], row + 1), row[1], row[2], row[3]);
        }
        if (fclose(fp)) { perror(out); return 2; }
    }
    printf("{\"seconds\": %.9g, \"steps\": %ld, \"rhs_evals\": %ld, \"jac_evals\": %ld, "
           "\"lin_setups\": %ld, \"max_order\": %d}\n", best, nst, nfe, nje, nsetups, qmax);

    free(rec);
    CVodeFree(&cv);
    SUNLinSolFree(LS);
    SUNMatDestroy(A);
    N_VDestroy(y); N_VDestroy(y0); N_VDestroy(atol);
    SUNContext_Free(&ctx);
    return 0;
}
