/* Periodic steady state of a mechanism driven at constant speed, by
 * shooting (include/flexcms/dyn.h, docs/frf.md).
 *
 * The state x is the elastic coordinates and rates of every flexible body;
 * the rigid coordinates follow from the prescribed motion and the joints.
 * One shot is the integrator's own map over a period: a simulation
 * assembled at t = 0 from x (the consistent state nearest to it, xa) and
 * stepped to T at a fixed step, giving x(T).  Newton drives
 * r(x) = x(T) - xa to zero; its Jacobian is the shot's, column by column
 * from perturbed shots (forward differences), so the monodromy matrix of
 * the variational equations about the orbit, Phi = dx(T)/dxa, comes with
 * it: its eigenvalues are the Floquet multipliers of the discretised
 * motion.  Where the joints hold elastic coordinates (the full
 * floating-frame dynamics) the assembly moves x onto the constraints, so
 * the perturbations are measured at the assembled state: Phi = dF dXa^-1
 * and the Newton step solves (dF - dXa) c = -r. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_impl.h"

void dyn_shoot_opts_default(dyn_shoot_opts *o)
{
    memset(o, 0, sizeof *o);
    o->max_iter = 12;
    o->tol = 1e-8;
    o->fd_step = 1e-6;
    o->scale = 1e-9;
}

void dyn_shoot_destroy(dyn_shoot **ps)
{
    if (!ps || !*ps) return;
    dyn_shoot *s = *ps;
    free(s->x);
    free(s->Phi);
    free(s->res);
    dyn_floquet_destroy(&s->floquet);
    free(s);
    *ps = NULL;
}

/* The one joint with a prescribed motion of constant rate (an rpm driver
 * or any f(0) + w t). */
fx_code dyn_shoot_driver(const dyn_model *m, size_t *joint, double *omega, fx_ctx *ctx)
{
    size_t found = m->njoints, nmotion = 0;
    double w = 0.0;
    for (size_t ji = 0; ji < m->njoints; ji++) {
        const dyn__joint *j = &m->joints[ji];
        if (!j->motion) continue;
        nmotion++;
        double f0[3], f1[3], f2[3];
        dyn__motion_eval(j, 0.0, f0);
        dyn__motion_eval(j, 0.37, f1);
        dyn__motion_eval(j, 1.9, f2);
        const double tol = 1e-9 * fabs(f0[1]);
        if (j->table || !(fabs(f0[1]) > 0) || fabs(f1[1] - f0[1]) > tol ||
            fabs(f2[1] - f0[1]) > tol || fabs(f0[2]) > tol || fabs(f1[2]) > tol)
            return FX_FAIL(ctx, FX_EINVAL, "joint '%s': its prescribed motion is not a constant "
                           "speed (rate %g at t = 0, %g at t = 1.9); a periodic steady state "
                           "needs a driver 'rpm: N' or motion 'A + W*t'", j->name, f0[1],
                           f2[1]);
        found = ji;
        w = f0[1];
    }
    if (nmotion != 1)
        return FX_FAIL(ctx, FX_EINVAL, "a periodic steady state needs exactly one joint driven "
                       "at constant speed (the mechanism has %zu prescribed motions)", nmotion);
    *joint = found;
    *omega = w;
    return FX_OK;
}

fx_code dyn_shoot_set_speed(dyn_model *m, size_t joint, double omega, fx_ctx *ctx)
{
    if (joint >= m->njoints || !m->joints[joint].motion || m->joints[joint].table)
        return FX_FAIL(ctx, FX_EINVAL, "joint %zu has no prescribed motion by an expression",
                       joint);
    if (!isfinite(omega) || omega == 0)
        return FX_FAIL(ctx, FX_EINVAL, "speed %g rad/s: expected a finite non-zero speed",
                       omega);
    dyn__joint *j = &m->joints[joint];
    double f[3];
    dyn__motion_eval(j, 0.0, f);
    char *text = fx_aprintf(ctx, "%.17g + %.17g*t", f[0], omega);
    if (!text) return fx_ctx_code(ctx);
    dyn__expr e;
    fx_code rc = dyn__expr_parse(&e, text, 0, NULL, "speed", ctx);
    free(text);
    if (rc) return rc;
    dyn__expr_free(&j->mexpr);
    j->mexpr = e;
    return FX_OK;
}

/* What a shot needs, allocated once. */
typedef struct shot_ws {
    const dyn_model *m;
    dyn_opts o;              /* fixed step period / steps                       */
    double period;
    size_t steps, n, nq;
    size_t *at;              /* n / 2 indices of the elastic coordinates in q   */
    double *q0, *v0;         /* nq: the nominal assembly at t = 0               */
    double *q, *v;           /* nq scratch                                      */
} shot_ws;

/* One shot from x: the assembled state xa and x(T) (n each). */
static fx_code shot(shot_ws *w, const double *x, double *xa, double *xT, fx_ctx *ctx)
{
    const size_t ne = w->n / 2;
    dyn_sim *s = NULL;
    fx_code rc = dyn_sim_create(&s, w->m, &w->o, ctx);
    if (rc) return rc;
    memcpy(w->q, w->q0, w->nq * sizeof *w->q);
    memcpy(w->v, w->v0, w->nq * sizeof *w->v);
    for (size_t i = 0; i < ne; i++) {
        w->q[w->at[i]] = x[i];
        w->v[w->at[i]] = x[ne + i];
    }
    if ((rc = dyn_sim_restart_state(s, w->q, w->v, ctx))) goto done;
    for (size_t i = 0; i < ne; i++) {
        xa[i] = dyn_sim_q(s)[w->at[i]];
        xa[ne + i] = dyn_sim_qd(s)[w->at[i]];
    }
    for (size_t k = 0; k < w->steps; k++)
        if ((rc = dyn_sim_step(s, w->period, ctx))) goto done;
    for (size_t i = 0; i < ne; i++) {
        xT[i] = dyn_sim_q(s)[w->at[i]];
        xT[ne + i] = dyn_sim_qd(s)[w->at[i]];
    }
done:
    dyn_sim_destroy(&s);
    return rc;
}

/* The inf-norm of x with the rates over omega (units of the coordinates). */
static double scaled_norm(const double *x, size_t n, double omega)
{
    double r = 0.0;
    for (size_t i = 0; i < n; i++) r = fmax(r, fabs(x[i]) / (i < n / 2 ? 1.0 : omega));
    return r;
}

fx_code dyn_shoot_periodic(const dyn_model *m, const dyn_opts *o, double period,
                           const dyn_shoot_opts *so, dyn_shoot **out, fx_ctx *ctx)
{
    dyn_shoot_opts d;
    dyn_shoot_opts_default(&d);
    if (!so) so = &d;
    const int max_iter = so->max_iter > 0 ? so->max_iter : d.max_iter;
    const double tol = so->tol > 0 ? so->tol : d.tol;
    const double fd = so->fd_step > 0 ? so->fd_step : d.fd_step;
    const double floor = so->scale > 0 ? so->scale : d.scale;
    if (!(period > 0) || !isfinite(period) || !(o->h > 0))
        return FX_FAIL(ctx, FX_EINVAL, "periodic steady state: period %g s, step %g s; expected "
                       "both finite and > 0", period, o->h);
    size_t ne = 0;
    for (size_t bi = 1; bi < m->nbodies; bi++) ne += m->bodies[bi].nf;
    if (!ne)
        return FX_FAIL(ctx, FX_EINVAL, "periodic steady state: the mechanism has no elastic "
                       "coordinates (no flexible body)");
    const double steps_d = so->steps ? (double)so->steps : ceil(period / o->h - 1e-9);
    if (!(steps_d >= 1 && steps_d <= 1e8))
        return FX_FAIL(ctx, FX_EINVAL, "periodic steady state: %g steps per period (period "
                       "%g s, step %g s); expected 1 to 1e8", steps_d, period, o->h);
    const size_t n = 2 * ne;
    const double omega = 2 * M_PI / period;
    shot_ws w = {.m = m, .o = *o, .period = period, .steps = (size_t)steps_d, .n = n,
                 .nq = dyn__nq(m)};
    w.o.adaptive = 0;
    w.o.h = period / (double)w.steps;
    dyn_shoot *sh = fx_calloc(ctx, 1, sizeof *sh);
    w.at = fx_malloc(ctx, ne, sizeof *w.at);
    double *vq = fx_malloc(ctx, 4 * w.nq, sizeof *vq);
    double *vn = fx_malloc(ctx, 6 * n, sizeof *vn);
    double *J = fx_malloc(ctx, 3 * n * n, sizeof *J);
    lapack_int *ipiv = fx_malloc(ctx, n, sizeof *ipiv);
    if (sh) {
        sh->x = fx_malloc(ctx, n, sizeof *sh->x);
        sh->Phi = fx_malloc(ctx, n * n, sizeof *sh->Phi);
        sh->res = fx_calloc(ctx, (size_t)max_iter + 1, sizeof *sh->res);
    }
    fx_code rc = fx_ctx_code(ctx);
    dyn_sim *s0 = NULL;
    if (rc) goto fail;
    sh->n = n;
    sh->period = period;
    sh->steps = w.steps;
    w.q0 = vq;
    w.v0 = vq + w.nq;
    w.q = vq + 2 * w.nq;
    w.v = vq + 3 * w.nq;
    double *xa = vn, *xT = vn + n, *r = vn + 2 * n, *xp = vn + 3 * n, *xaj = vn + 4 * n;
    double *xTj = vn + 5 * n;
    double *dF = J, *dX = J + n * n, *A = J + 2 * n * n;
    for (size_t bi = 1, k = 0; bi < m->nbodies; bi++)
        for (size_t j = 0; j < m->bodies[bi].nf; j++)
            w.at[k++] = m->bodies[bi].off + dyn__nframe(m) + j;
    /* The nominal assembly: the rigid coordinates' start and the guess. */
    if ((rc = dyn_sim_create(&s0, m, &w.o, ctx))) goto fail;
    memcpy(w.q0, dyn_sim_q(s0), w.nq * sizeof *w.q0);
    memcpy(w.v0, dyn_sim_qd(s0), w.nq * sizeof *w.v0);
    dyn_sim_destroy(&s0);
    for (size_t i = 0; i < ne; i++) {
        sh->x[i] = so->guess ? so->guess[i] : w.q0[w.at[i]];
        sh->x[ne + i] = so->guess ? so->guess[ne + i] : w.v0[w.at[i]];
    }
    for (int k = 0;; k++) {
        if ((rc = shot(&w, sh->x, xa, xT, ctx))) {
            FX_PREFIX(ctx, rc, "periodic steady state, Newton iteration %d", k);
            goto fail;
        }
        for (size_t i = 0; i < n; i++) r[i] = xT[i] - xa[i];
        const double size = fmax(fmax(scaled_norm(xa, n, omega), scaled_norm(xT, n, omega)),
                                 floor);
        const double res = scaled_norm(r, n, omega) / size;
        sh->res[k] = res;
        sh->iters = k;
        fx_info(ctx, "periodic steady state: iteration %d: residual %.3g", k, res);
        if (!isfinite(res) || (k > 0 && res > 10 * sh->res[k - 1] && res > sh->res[0])) {
            rc = FX_FAIL(ctx, FX_ENOCONV, "periodic steady state: Newton diverged at iteration "
                         "%d: residual |x(T) - x(0)| %.3g after %.3g at iteration %d (period "
                         "%g s; near a resonance, or a step too large for the motion?)", k, res,
                         sh->res[k - (k > 0)], k - (k > 0), period);
            goto fail;
        }
        /* The Jacobian at this state: one perturbed shot per column. */
        for (size_t j = 0; j < n; j++) {
            const double dj = fd * size * (j < ne ? 1.0 : omega);
            memcpy(xp, sh->x, n * sizeof *xp);
            xp[j] += dj;
            if ((rc = shot(&w, xp, xaj, xTj, ctx))) {
                FX_PREFIX(ctx, rc, "periodic steady state, Newton iteration %d, Jacobian column "
                          "%zu", k, j + 1);
                goto fail;
            }
            for (size_t i = 0; i < n; i++) {
                dF[i + n * j] = (xTj[i] - xT[i]) / dj;
                dX[i + n * j] = (xaj[i] - xa[i]) / dj;
            }
        }
        if (res <= tol) break;
        if (k == max_iter) {
            rc = FX_FAIL(ctx, FX_ENOCONV, "periodic steady state: Newton did not converge in %d "
                         "iterations: residual %.3g at iteration %d, %.3g at iteration 0 (wanted "
                         "%g)", max_iter, res, k, sh->res[0], tol);
            goto fail;
        }
        for (size_t i = 0; i < n * n; i++) A[i] = dF[i] - dX[i];
        for (size_t i = 0; i < n; i++) r[i] = -r[i];
        lapack_int info = LAPACKE_dgesv(LAPACK_COL_MAJOR, (lapack_int)n, 1, A, (lapack_int)n,
                                        ipiv, r, (lapack_int)n);
        if (info != 0) {
            rc = FX_FAIL(ctx, FX_ESINGULAR, "periodic steady state: at Newton iteration %d the "
                         "shooting matrix Phi - I is singular at state %d (a Floquet multiplier "
                         "at 1: an undamped mode in resonance with the drive?)", k, (int)info);
            goto fail;
        }
        for (size_t i = 0; i < n; i++) sh->x[i] += r[i];
    }
    /* Phi = dF dX^-1: dX' Phi' = dF'. */
    for (size_t i = 0; i < n; i++) {
        sh->x[i] = xa[i];
        for (size_t j = 0; j < n; j++) {
            A[j + n * i] = dX[i + n * j];
            sh->Phi[j + n * i] = dF[i + n * j];
        }
    }
    lapack_int info = LAPACKE_dgesv(LAPACK_COL_MAJOR, (lapack_int)n, (lapack_int)n, A,
                                    (lapack_int)n, ipiv, sh->Phi, (lapack_int)n);
    if (info != 0) {
        rc = FX_FAIL(ctx, FX_ESINGULAR, "periodic steady state: the assembly removes elastic "
                     "state %d (the joints fix it): no monodromy matrix over these coordinates",
                     (int)info);
        goto fail;
    }
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < i; j++) {
            const double t = sh->Phi[i + n * j];
            sh->Phi[i + n * j] = sh->Phi[j + n * i];
            sh->Phi[j + n * i] = t;
        }
    if ((rc = dyn_floquet_monodromy(n, sh->Phi, &sh->floquet, ctx))) goto fail;
    free(w.at);
    free(vq);
    free(vn);
    free(J);
    free(ipiv);
    *out = sh;
    return FX_OK;
fail:
    dyn_sim_destroy(&s0);
    free(w.at);
    free(vq);
    free(vn);
    free(J);
    free(ipiv);
    dyn_shoot_destroy(&sh);
    return rc;
}

void dyn_stability_destroy(dyn_stability **ps)
{
    if (!ps || !*ps) return;
    dyn_stability *s = *ps;
    free(s->speed);
    free(s->rho);
    free(s->residual);
    free(s->iters);
    free(s->steps);
    free(s->mre);
    free(s->mim);
    free(s->coord);
    free(s->band);
    free(s);
    *ps = NULL;
}

fx_code dyn_stability_sweep(dyn_model *m, const dyn_opts *o, const double *speeds,
                            size_t npoints, const dyn_shoot_opts *so, dyn_stability **out,
                            fx_ctx *ctx)
{
    size_t joint;
    double w0;
    if (dyn_shoot_driver(m, &joint, &w0, ctx)) return fx_ctx_code(ctx);
    if (!npoints) return FX_FAIL(ctx, FX_EINVAL, "stability: no speed to analyse");
    size_t ne = 0;
    for (size_t bi = 1; bi < m->nbodies; bi++) ne += m->bodies[bi].nf;
    const size_t n = 2 * ne;
    dyn_stability *st = fx_calloc(ctx, 1, sizeof *st);
    if (st) {
        st->speed = fx_malloc(ctx, npoints, sizeof *st->speed);
        st->rho = fx_malloc(ctx, npoints, sizeof *st->rho);
        st->residual = fx_malloc(ctx, npoints, sizeof *st->residual);
        st->iters = fx_malloc(ctx, npoints, sizeof *st->iters);
        st->steps = fx_malloc(ctx, npoints, sizeof *st->steps);
        st->mre = fx_malloc(ctx, (n ? n : 1) * npoints, sizeof *st->mre);
        st->mim = fx_malloc(ctx, (n ? n : 1) * npoints, sizeof *st->mim);
        st->coord = fx_malloc(ctx, npoints, sizeof *st->coord);
        st->band = fx_malloc(ctx, 2 * npoints, sizeof *st->band);
    }
    double *guess = fx_malloc(ctx, n ? n : 1, sizeof *guess);
    fx_code rc = fx_ctx_code(ctx);
    dyn_shoot *sh = NULL;
    if (rc) goto done;
    st->joint = joint;
    st->speed0 = w0;
    st->n = n;
    st->npoints = npoints;
    dyn_shoot_opts sopt;
    if (so) sopt = *so;
    else dyn_shoot_opts_default(&sopt);
    for (size_t k = 0; k < npoints; k++) {
        const double w = speeds[k];
        if ((rc = dyn_shoot_set_speed(m, joint, w, ctx))) goto done;
        /* continuation: the last speed's orbit is the next one's guess */
        sopt.guess = k ? guess : (so ? so->guess : NULL);
        rc = dyn_shoot_periodic(m, o, 2 * M_PI / fabs(w), &sopt, &sh, ctx);
        if (rc) {
            FX_PREFIX(ctx, rc, "stability at %.6g rpm (speed %zu of %zu)", w * 30 / M_PI, k + 1,
                      npoints);
            goto done;
        }
        fx_info(ctx, "stability: %.6g rpm: largest |multiplier| %.6g, %d Newton iterations",
                w * 30 / M_PI, sh->floquet->rho, sh->iters);
        st->speed[k] = w;
        st->rho[k] = sh->floquet->rho;
        st->residual[k] = sh->res[sh->iters];
        st->iters[k] = sh->iters;
        st->steps[k] = sh->steps;
        memcpy(st->mre + n * k, sh->floquet->mre, n * sizeof *st->mre);
        memcpy(st->mim + n * k, sh->floquet->mim, n * sizeof *st->mim);
        st->coord[k] = 0;
        for (size_t i = 1; i < n / 2; i++)
            if (sh->floquet->vbig[i] > sh->floquet->vbig[st->coord[k]]) st->coord[k] = i;
        memcpy(guess, sh->x, n * sizeof *guess);
        dyn_shoot_destroy(&sh);
        const int unstable = st->rho[k] > 1 + DYN_STABILITY_MARGIN;
        const int was = k > 0 && st->rho[k - 1] > 1 + DYN_STABILITY_MARGIN;
        if (unstable && !was) st->band[2 * st->nbands++] = k;
        if (unstable) st->band[2 * st->nbands - 1] = k;
    }
done:
    /* the model keeps its own speed (a failure's message stays the first) */
    {
        const fx_code rs = dyn_shoot_set_speed(m, joint, w0, ctx);
        if (!rc) rc = rs;
    }
    free(guess);
    if (!rc) {
        *out = st;
        return FX_OK;
    }
    dyn_shoot_destroy(&sh);
    dyn_stability_destroy(&st);
    return rc;
}
