// contessa command line: dispatches to one command per file (cmd_*.cpp).
#include <cstdio>
int main() { std::puts("contessa"); return 0; }
