#include <cstdio>
int main() { std::puts("vsl: demo coming"); return 0; }
