// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
int main() { std::puts("vox: under construction"); return 0; }
