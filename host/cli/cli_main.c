/* The retex executable's entry point; everything else is in rx_cli_main
 * (main.c), which the command-line fuzzer calls without this file. */
#include "cli/cli.h"

int main(int argc, char **argv)
{
	rx_cli_malloc(0);
	return rx_cli_main(argc, argv);
}
