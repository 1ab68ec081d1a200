/* flexcms linearize: natural frequencies, damping ratios and mode shapes of a
 * mechanism study linearised about a configuration (dyn_linearize). */
#include <cblas.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_model.h"
#include "commands.h"
#include "flexcms/dyn.h"

static const char help[] =
    "Usage: flexcms linearize [OPTIONS] STUDY.yaml\n"
    "\n"
    "Linearises the mechanism of a study file (docs/study-file.md) about its\n"
    "assembled initial configuration, or the configuration reached at --at TIME,\n"
    "with the velocities set to zero (a frozen pose: centrifugal and Coriolis\n"
    "effects of the motion are not included; --moving keeps them), and prints the natural\n"
    "frequencies, damping ratios and mode shapes of the small oscillations\n"
    "about it.  Joints with a prescribed motion (drivers with motion or rpm) are\n"
    "locked: they count as constraints; torque drivers add their stiffness\n"
    "-dtau/dq and damping -dtau/dqd; gravity and the constraint forces of the\n"
    "static balance add their geometric stiffness (docs/dyn-studies.md).\n"
    "\n"
    "Options:\n"
    "      --at T          linearise at time T: integrate the study up to T first\n"
    "                      (default 0: the assembled initial configuration)\n"
    "      --equilibrium   first find the static equilibrium near the configuration\n"
    "                      (Newton, velocities zero; prescribed joints stay where\n"
    "                      their motion puts them at T)\n"
    "      --moving        linearise about the velocities too, as a steady motion\n"
    "                      (a constant spin: centrifugal stiffening and softening,\n"
    "                      gyroscopic coupling; the balance with accelerations zero)\n"
    "      --modes N       print at most N modes (default 20; JSON: all)\n"
    "      --fd-step H     relative central-difference step of the stiffness\n"
    "                      (default 1e-5)\n"
    "      --ss FILE.h5    write the state-space model (A, B, C, D over the modal\n"
    "                      coordinates and rates; docs/frf.md) for scipy.signal or\n"
    "                      a control toolbox: inputs the torques of the joints not\n"
    "                      locked, outputs the joint coordinates and gauge strains\n"
    "      --ss-force POINT  also the global force components at POINT as inputs\n"
    "                      (BODY.POINT; repeatable)\n"
    "      --ss-point POINT  also POINT's position components as outputs\n"
    "                      (repeatable)\n" CLI_PACKAGE_HELP CLI_COMMON_HELP;

/* --ss: the state-space model of the linearisation into path. */
static fx_code write_ss(const dyn_sim *s, const dyn_linear *l, const char *path,
                        const char *study, const dyn_ss_opts *so, dyn_ss **out, fx_ctx *ctx)
{
    fx_code rc = dyn_linear_ss(s, l, so, out, ctx);
    if (!rc && (rc = dyn_ss_write(*out, path, study, ctx))) dyn_ss_destroy(out);
    return rc;
}

static void json_ss(cli_json *j, const char *path, const dyn_ss *ss)
{
    cli_json_object(j, "state_space");
    cli_json_str(j, "file", path);
    cli_json_int(j, "states", (long long)ss->nx);
    cli_json_array(j, "inputs");
    for (size_t k = 0; k < ss->nu; k++) cli_json_str(j, NULL, ss->uname[k]);
    cli_json_array_end(j);
    cli_json_array(j, "outputs");
    for (size_t k = 0; k < ss->ny; k++) cli_json_str(j, NULL, ss->yname[k]);
    cli_json_array_end(j);
    cli_json_object_end(j);
}

/* The joint that moves most in mode k (index into the joints, or -1). */
static long dominant_joint(const dyn_linear *l, size_t k)
{
    long best = -1;
    double bv = 0.0;
    for (size_t j = 0; j < l->njoints; j++) {
        const double v = fabs(l->joint_shape[j + l->njoints * k]);
        if (v > bv) {
            bv = v;
            best = (long)j;
        }
    }
    return best;
}

int cmd_linearize(int argc, char **argv)
{
    static const struct option opts[] = {{"at", required_argument, NULL, 'A'},
                                         {"equilibrium", no_argument, NULL, 'E'},
                                         {"moving", no_argument, NULL, 'V'},
                                         {"modes", required_argument, NULL, 'N'},
                                         {"fd-step", required_argument, NULL, 'F'},
                                         {"ss", required_argument, NULL, 'S'},
                                         {"ss-force", required_argument, NULL, 'U'},
                                         {"ss-point", required_argument, NULL, 'P'},
                                         CLI_OPT_PACKAGE, CLI_COMMON_OPTIONS,
                                         {NULL, 0, NULL, 0}};
    cli_common co = {0};
    int help_shown = 0, c, equil = 0, moving = 0;
    double at = 0.0, fd = 0.0;
    long nshow = 20;
    const char *sspath = NULL, **ssf = NULL, **ssp = NULL, **pkg = NULL;
    size_t nssf = 0, nssp = 0, npkg = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, CLI_COMMON_SHORT, opts, NULL)) != -1) {
        if (c == 'A') {
            if (cli_parse_real("linearize", "--at", optarg, &at)) return CLI_USAGE;
        } else if (c == 'E') {
            equil = 1;
        } else if (c == 'V') {
            moving = 1;
        } else if (c == 'N') {
            if (cli_parse_count("linearize", "--modes", optarg, &nshow)) return CLI_USAGE;
        } else if (c == 'F') {
            if (cli_parse_real("linearize", "--fd-step", optarg, &fd)) return CLI_USAGE;
            if (!(fd > 0 && fd < 0.1))
                return cli_usage_error("linearize", "--fd-step: expected a step in (0, 0.1), "
                                       "got '%s'", optarg);
        } else if (c == 'S') {
            sspath = optarg;
        } else if (c == CLI_O_PACKAGE) {
            if (!cli_package("linearize", optarg, &pkg, &npkg)) {
                free(ssf);
                free(ssp);
                free(pkg);
                return CLI_USAGE;
            }
        } else if (c == 'U' || c == 'P') {
            const char ***v = c == 'U' ? &ssf : &ssp;
            size_t *n = c == 'U' ? &nssf : &nssp;
            const char **t = realloc(*v, (*n + 1) * sizeof *t);
            if (!t) {
                free(ssf);
                free(ssp);
                free(pkg);
                return cli_usage_error("linearize", "out of memory");
            }
            t[(*n)++] = optarg;
            *v = t;
        } else if (!cli_common_option(c, &co, &help_shown, help)) {
            free(ssf);
            free(ssp);
            free(pkg);
            return cli_bad_option("linearize");
        }
    }
    const dyn_ss_opts so = {.force = ssf, .nforce = nssf, .point = ssp, .npoint = nssp};
    if (!help_shown && !sspath && (nssf || nssp)) {
        free(ssf);
        free(ssp);
        free(pkg);
        return cli_usage_error("linearize", "--ss-force and --ss-point go with --ss FILE.h5");
    }
    if (help_shown) {
        free(ssf);
        free(ssp);
        free(pkg);
        return CLI_OK;
    }
    if (argc - optind != 1) {
        free(ssf);
        free(ssp);
        free(pkg);
        return cli_usage_error("linearize", "expected one STUDY.yaml, got %d arguments",
                               argc - optind);
    }
    const char *path = argv[optind];
    fx_ctx *ctx = fx_ctx_create();
    if (!ctx) {
        fprintf(stderr, "flexcms linearize: out of memory\n");
        free(ssf);
        free(ssp);
        free(pkg);
        return CLI_FAILED;
    }
    cli_common_apply(&co, ctx);
    if (!getenv("OPENBLAS_NUM_THREADS")) openblas_set_num_threads(1);
    int status = CLI_FAILED;
    dyn_study *st = NULL;
    dyn_sim *s = NULL;
    dyn_linear *l = NULL;
    dyn_ss *ss = NULL;
    double t0 = fx_wtime();
    if (dyn_study_read_pkg(path, npkg, pkg, &st, ctx)) goto done;
    fx_timing_add(ctx, "read", fx_wtime() - t0);
    dyn_model *m = dyn_study_model(st);
    const dyn_opts *o = dyn_study_opts(st);
    if (dyn_sim_create(&s, m, o, ctx)) goto done;
    t0 = fx_wtime();
    while (dyn_sim_time(s) < at - 1e-9 * o->h) {
        if (dyn_sim_step(s, at, ctx)) goto done;
        fx_progress(ctx, "integrate", dyn_sim_time(s), at);
    }
    fx_progress_end(ctx);
    if (at > 0) fx_timing_add(ctx, "integrate", fx_wtime() - t0);
    t0 = fx_wtime();
    dyn_lin_opts lo;
    dyn_lin_opts_default(&lo);
    lo.equilibrium = equil;
    lo.moving = moving;
    if (fd > 0) lo.fd_step = fd;
    if (dyn_linearize(s, &lo, &l, ctx)) goto done;
    fx_timing_add(ctx, "linearize", fx_wtime() - t0);
    if (sspath && write_ss(s, l, sspath, path, &so, &ss, ctx)) goto done;
    if (co.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "study", path);
        cli_json_str(&j, "title", dyn_study_title(st));
        cli_json_num(&j, "time", l->t);
        cli_json_bool(&j, "equilibrium", equil);
        cli_json_bool(&j, "moving", moving);
        if (equil) cli_json_int(&j, "equilibrium_iterations", l->eq_iters);
        cli_json_num(&j, "balance_offset", l->residual);
        cli_json_int(&j, "free_coordinates", (long long)l->nfree);
        cli_json_num(&j, "free_acceleration", l->free_accel);
        cli_json_int(&j, "coordinates", (long long)l->nq);
        cli_json_int(&j, "constraints", (long long)l->nc);
        cli_json_int(&j, "independent_constraints", (long long)l->rank);
        cli_json_int(&j, "dofs", (long long)l->nmodes);
        cli_json_num(&j, "stiffness_asymmetry", l->asym);
        cli_json_bool(&j, "damped", l->damped);
        cli_json_nums(&j, "frequencies_hz", l->freq_hz, l->nmodes);
        cli_json_nums(&j, "damping_ratios", l->zeta, l->nmodes);
        cli_json_nums(&j, "damped_frequencies_hz", l->damped_hz, l->nmodes);
        cli_json_array(&j, "modes");
        for (size_t k = 0; k < l->nmodes; k++) {
            cli_json_object(&j, NULL);
            cli_json_int(&j, "mode", (long long)k + 1);
            cli_json_num(&j, "frequency_hz", l->freq_hz[k]);
            cli_json_num(&j, "damping_ratio", l->zeta[k]);
            cli_json_object(&j, "joints");
            for (size_t jt = 0; jt < l->njoints; jt++)
                cli_json_num(&j, dyn_joint_name(m, jt), l->joint_shape[jt + l->njoints * k]);
            cli_json_object_end(&j);
            cli_json_object(&j, "elastic");
            for (size_t b = 1; b < dyn_model_nbodies(m); b++) {
                const size_t nf = dyn_body_nelastic(m, b);
                if (!nf) continue;
                cli_json_nums(&j, dyn_body_name(m, b), dyn_linear_elastic(l, m, b, k), nf);
            }
            cli_json_object_end(&j);
            cli_json_object_end(&j);
        }
        cli_json_array_end(&j);
        if (ss) json_ss(&j, sspath, ss);
        cli_json_timings(&j, ctx);
        cli_json_end(&j);
    } else if (!co.quiet) {
        printf("%s: %s\n", path, dyn_study_title(st));
        printf("  linearised at t = %g s%s%s: %zu coordinates, %zu constraints (%zu "
               "independent), %zu DOFs\n", l->t, moving ? " about the motion (velocities kept)" : "",
               equil ? " after the static equilibrium" : "", l->nq, l->nc, l->rank, l->nmodes);
        if (equil) printf("  equilibrium: %d Newton iterations\n", l->eq_iters);
        printf("  distance to the static balance %.3g%s\n", l->residual,
               l->residual > 1e-6 ? " (not a static equilibrium: a frozen pose)" : "");
        if (l->nfree)
            printf("  %zu free coordinate%s (a motion no stiffness holds: 0 Hz)%s\n", l->nfree,
                   l->nfree > 1 ? "s" : "",
                   l->free_accel > 0 ? ", accelerated by the out-of-balance forces" : "");
        printf("    %4s %14s %12s %14s  %s\n", "mode", "frequency Hz", "damping", "damped Hz",
               "largest joint motion");
        for (size_t k = 0; k < l->nmodes && (long)k < nshow; k++) {
            const long jd = dominant_joint(l, k);
            char zeta[32], dhz[32];
            if (isnan(l->zeta[k])) snprintf(zeta, sizeof zeta, "%s", "-");
            else snprintf(zeta, sizeof zeta, "%.4g", l->zeta[k]);
            if (isnan(l->damped_hz[k])) snprintf(dhz, sizeof dhz, "%s", "-");
            else snprintf(dhz, sizeof dhz, "%.6g", l->damped_hz[k]);
            printf("    %4zu %14.6g %12s %14s  %s\n", k + 1, l->freq_hz[k], zeta, dhz,
                   jd >= 0 ? dyn_joint_name(m, (size_t)jd) : "-");
        }
        if (ss)
            printf("  state-space model: %s (%zu states, %zu inputs, %zu outputs)\n", sspath,
                   ss->nx, ss->nu, ss->ny);
        if ((long)l->nmodes > nshow)
            printf("    ... %zu more (--modes N, --json)\n", l->nmodes - (size_t)nshow);
        cli_print_timings(&co, ctx);
    }
    status = CLI_OK;
done:
    if (status != CLI_OK) status = cli_fail("linearize", ctx);
    dyn_ss_destroy(&ss);
    dyn_linear_destroy(&l);
    dyn_sim_destroy(&s);
    dyn_study_destroy(&st);
    fx_ctx_destroy(&ctx);
    free(ssf);
    free(ssp);
    free(pkg);
    return status;
}
