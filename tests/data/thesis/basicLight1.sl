/* -- basicLight1.sl -- */
light basicLight1( float intensity = 1.0 )
{
    solar()
        Cl = intensity * color (1, 1, 1); /* Cl: final lightcolor */
}
