/* bumpy: RISpec 3.2 standard displacement shader. Moves P along the normal by
 * Km times the texture value at (s, t), then recomputes N. */
displacement bumpy(float Km = 1; string texturename = "";)
{
    float amp = 0;
    if (texturename != "")
        amp = Km * float texture(texturename);
    P += amp * normalize(N);
    N = calculatenormal(P);
}
