/* What flexcms reduce and flexcms compare share: loading MODEL (a mesh or
 * deck, or a folder of matrices) with the joint centre nodes asked for, and
 * the interface / reduction options. */
#ifndef FLEXCMS_RED_CLI_H
#define FLEXCMS_RED_CLI_H

#include "flexcms/fe.h"
#include "flexcms/reduce.h"

typedef struct red_cli_model {
    fe_model *model;         /* the mesh, or the geometry of a matrix set (may be NULL) */
    fe_system *sys;
} red_cli_model;

/* --section and --dim for meshes without properties (gmsh), as in flexcms
 * assemble. */
enum { RED_CLI_MAX_ASSIGN = 64 };
typedef struct red_cli_read {
    fe_read_opts ro;
    fe_group_assign assign[RED_CLI_MAX_ASSIGN];
    char groups[RED_CLI_MAX_ASSIGN][128];
} red_cli_read;
#define RED_CLI_READ_OPTIONS \
    {"section", required_argument, NULL, 'S'}, {"dim", required_argument, NULL, 'D'}, \
    {"step", required_argument, NULL, 'T'}, {"strict", no_argument, NULL, 'X'}
/* Handles option c ('S', 'D', 'T' or 'X'); returns 1 if handled, 0 if c is another
 * option, CLI_USAGE + 10 (the message printed) if its argument is wrong. */
int red_cli_read_option(const char *cmd, int c, const char *arg, red_cli_read *rd);

/* MODEL is a file fe_model_read accepts (with the read options ro, may be
 * NULL) (assembled here, after adding the
 * joints "NAME=RING[:rbe2|rbe3]") or a folder holding K.mtx, M.mtx and
 * dofs.txt (fe_system_write_mtx's layout; node coordinates from the mesh
 * `geometry`, which may be NULL). */
FX_NODISCARD fx_code red_cli_load(const char *path, const fe_read_opts *ro,
                                  const char *geometry,
                                  const char *const *joints, size_t njoints,
                                  red_cli_model *out, fx_ctx *ctx);
void red_cli_model_free(red_cli_model *m, fx_ctx *ctx);

/* The body's checks as the JSON object "checks" (flexcms reduce and info). */
struct cli_json;
void red_cli_json_checks(struct cli_json *j, const red_body *b);
/* One line on the Sturm certification of the fixed-interface modes. */
void red_cli_print_sturm(const red_body *b);

/* The command line joined by spaces, for provenance. */
void red_cli_join(int argc, char **argv, char *buf, size_t size);

#endif
