#include "commands.h"
namespace agglofit::app {
void RegisterDemo(CLI::App&) {}
}
