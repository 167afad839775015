/* envlight: an environment light shadowed by ray-traced ambient occlusion,
 * the baseline the thesis compares SH shadows against (chapter 6). Light
 * arrives "from the normal" (illuminate from Ps + Ns), so a surface's
 * diffuse() receives intensity * lightcolor * environment * (1 - occlusion)
 * and specular() ignores it (__nonspecular = 1).
 *   samples   occlusion rays per point
 *   maxdist   occluders further than this are ignored
 *   envmap    optional environment map looked up along the normal (world)
 */
light envlight(float intensity = 1;
               color lightcolor = 1;
               float samples = 64;
               float maxdist = 1e30;
               float bias = 0.01;
               string envmap = "";
               output varying float __nonspecular = 1;
               output varying float __occlusion = 0;)
{
    normal Ns = normalize(N);
    illuminate(Ps + Ns) {
        float occ = occlusion(Ps, Ns, samples, "maxdist", maxdist, "bias", bias);
        color env = 1;
        if (envmap != "")
            env = color environment(envmap, vtransform("world", vector Ns));
        __occlusion = occ;
        Cl = intensity * lightcolor * env * (1 - occ);
    }
}
