surface regress4() { while (1) { break 1e30; } }
