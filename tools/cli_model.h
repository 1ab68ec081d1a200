/* The model options that flexcms modes, reduce and compare share, parsed
 * once: MODEL and how to read it (--section, --dim, --joint, --geometry),
 * the interface (-i) and the mode count (-n or --fmax).  The model is then
 * loaded by fe_system_load, the one rule for what a MODEL names. */
#ifndef FLEXCMS_CLI_MODEL_H
#define FLEXCMS_CLI_MODEL_H

#include <getopt.h>

#include "flexcms/fe.h"

/* Option codes (getopt_long's val) of the shared options. */
enum { CLI_O_INTERFACE = 'i', CLI_O_MODES = 'n', CLI_O_FMAX = 0x300, CLI_O_JOINT,
       CLI_O_SECTION, CLI_O_DIM, CLI_O_GEOMETRY, CLI_O_STEP, CLI_O_STRICT };

#define CLI_OPT_INTERFACE {"interface", required_argument, NULL, CLI_O_INTERFACE}
#define CLI_OPT_COUNT(name)                               \
    {name, required_argument, NULL, CLI_O_MODES},         \
    {"fmax", required_argument, NULL, CLI_O_FMAX}
#define CLI_OPT_READ                                      \
    {"section", required_argument, NULL, CLI_O_SECTION},  \
    {"dim", required_argument, NULL, CLI_O_DIM},          \
    {"geometry", required_argument, NULL, CLI_O_GEOMETRY}, \
    {"step", required_argument, NULL, CLI_O_STEP},        \
    {"strict", no_argument, NULL, CLI_O_STRICT}
#define CLI_OPT_JOINT {"joint", required_argument, NULL, CLI_O_JOINT}

#define CLI_MODEL_HELP                                                               \
    "MODEL is a mesh or deck (.inp, .msh, .unv: assembled here), a folder from\n"   \
    "flexcms assemble --mtx (K.mtx, M.mtx, dofs.txt), a CalculiX jobname.sti or\n"  \
    "jobname.mas (with the .mas, .sti and .dof beside it), a stiffness file\n"      \
    "P_K.mtx (Matrix Market, with P_M.mtx and P_dofs.txt) or NAME_STIF1.mtx\n"      \
    "(Abaqus, with NAME_MASS1.mtx) or the mass file of such a pair, or a prefix\n"  \
    "P of P_K.mtx and P_M.mtx (docs/formats.md, \"What a MODEL is\").\n"

typedef struct cli_model {
    const char *path;            /* MODEL                                   */
    fe_read_opts ro;             /* --section, --dim, --step, --strict      */
    fe_group_assign *assign;     /* ro.nassign of them                      */
    char **group;                /* their group names                       */
    const char **joint;          /* --joint NAME=RING[:rbe2|rbe3]           */
    size_t njoint;
    const char *geometry;        /* --geometry MESH (matrices)              */
    const char **iface;          /* -i SPEC                                 */
    size_t niface;
    long nmodes;                 /* -n N (>= 0), -1: not given              */
    double fmax_hz;              /* --fmax HZ, 0: not given                 */
} cli_model;

/* Appends arg to a list of option arguments (*n of them, grown as
 * needed); 0 when out of memory (the usage error printed). */
int cli_push(const char *cmd, const char ***list, size_t *n, const char *arg);
/* --package NAME=DIR, where a URDF's package://NAME/ paths are (link,
 * simulate, linearize): appended to *list (*n); 0 with the usage error
 * printed when it is not NAME=DIR or out of memory. */
enum { CLI_O_PACKAGE = 0x400 };
#define CLI_OPT_PACKAGE {"package", required_argument, NULL, CLI_O_PACKAGE}
#define CLI_PACKAGE_HELP                                                            \
    "      --package NAME=DIR  a URDF's package://NAME/ paths are in DIR (a robot\n" \
    "                     study's urdf: too; before the study's robot: packages:;\n"  \
    "                     repeatable)\n"
int cli_package(const char *cmd, const char *arg, const char ***list, size_t *n);
/* "N1,N2,..." (any count of counts >= 0) into a new array *v of *n; 0 with
 * the usage error printed when it is not that. */
int cli_parse_counts(const char *cmd, const char *opt, const char *arg, size_t **v,
                     size_t *n);

/* --lumped[=hrz|rowsum] (arg NULL: hrz); 0 with the usage error printed. */
int cli_parse_lumped(const char *cmd, const char *arg, fe_mass_kind *mass);

/* After the options: the context of the command's work (the common
 * options applied), or NULL with *status the exit status: usage when
 * nonzero, CLI_OK after --help, CLI_FAILED (said) when out of memory. */
struct cli_common;
fx_ctx *cli_start(const char *cmd, int usage, int help_shown, const struct cli_common *co,
                  int *status);

void cli_model_init(cli_model *mo);
void cli_model_free(cli_model *mo);
/* Handles option c: 1 if it is a model option, 0 if not, -1 if its
 * argument is wrong (the message printed). */
int cli_model_option(const char *cmd, int c, const char *arg, cli_model *mo);
/* After getopt: exactly one MODEL argument (returns CLI_OK or the usage
 * error printed). */
int cli_model_arg(const char *cmd, cli_model *mo, int argc, char **argv);
/* Options for meshes (--section, --dim, --step, --strict, --joint, and `other`, the
 * command's own, when nonzero) with a MODEL of matrices: the usage error
 * printed (naming them as `names`); CLI_OK otherwise. */
int cli_model_mesh_only(const char *cmd, const cli_model *mo, const char *path, int other,
                        const char *names);
/* Exactly one of -n and --fmax (CLI_OK or the usage error printed). */
int cli_model_need_count(const char *cmd, const cli_model *mo);

/* Loads MODEL (or, with mass/dofs, the stiffness file path) with the
 * joints added to a mesh; ao (may be NULL) for the assembly of a mesh;
 * need_map refuses matrices without a DOF map. */
FX_NODISCARD fx_code cli_model_load(const cli_model *mo, const char *path,
                                    const fe_assemble_opts *ao, const char *mass,
                                    const char *dofs, int need_map, fe_model **model,
                                    fe_system **sys, fx_ctx *ctx);

#endif
