surface regress2() { float a[2] = {1, 2}; a[1e39] = 1; a[-1e39] = 2; a[1e39 - 1e39] = 3; }
