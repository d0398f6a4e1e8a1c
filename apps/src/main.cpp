// The lsps command: `lsps train | update | play | settings` (see apps/README.md).
#include "lsps/apps/commands.hpp"

int main(int argc, char** argv) { return lsps::apps::run_cli(argc, argv); }
