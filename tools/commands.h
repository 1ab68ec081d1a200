/* The sub-commands of flexcms: one file tools/cmd_NAME.c each. */
#ifndef FLEXCMS_COMMANDS_H
#define FLEXCMS_COMMANDS_H

int cmd_inspect(int argc, char **argv);

#endif
