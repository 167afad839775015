/* ambientlight: RISpec 3.2 standard light. Constant light from no direction
 * (L = 0), so only ambient() sees it. */
light ambientlight(float intensity = 1; color lightcolor = 1;)
{
    Cl = intensity * lightcolor;
    L = 0;
}
