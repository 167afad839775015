surface regress2() { float a[2] = {1, 2}; a[1e39] = 1; a[-1e39] = 2; while (1) { break 1e30; } }
