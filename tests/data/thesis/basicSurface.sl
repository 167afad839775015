/* -- basicSurface.sl -- */
surface basicSurface()
{                                /* N: surface normal */
    normal Nn = normalize ( N);  /* Os: surface opacity */
    Oi = Os;                     /* Oi: final surface opacity */
    Ci = Oi * Cs * diffuse (Nn); /* Cs: surface color */
}                                /* Ci: final surface Color */
