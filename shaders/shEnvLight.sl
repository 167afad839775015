/* shEnvLight: pass 3 of the SH pipeline for a light from every direction
 * (shpass' "latlong" and "sh" lights). The brick map of shRelightEnv holds
 * the shadowed irradiance of the environment per point ("irradiance",
 * filtered over shFilterRadius); the light delivers it from the normal
 * (illuminate from Ps + Ns, as envlight), so a surface's diffuse() receives
 * intensity * lightcolor * irradiance and specular() ignores it. A map's
 * sun split off for ray tracing comes from shSunLight beside it.
 */
plugin "shadeop_sh";

light shEnvLight(
    float intensity = 1;
    color lightcolor = 1;
    uniform string shPointCloud = "";
    uniform float shFilterRadius = 0.5;
    output varying float __nonspecular = 1;)
{
    /* The light comes along the normal the surface lights (Ns: the
     * faceforward'ed normal of diffuse(Nf)), and the map is read with the
     * surface's own N, the orientation shRelightEnv baked it with. */
    normal Nbaked = normalize(N);
    illuminate(Ps + normalize(Ns)) {
        color irradiance = 0;
        if (shPointCloud != "")
            texture3d(shPointCloud, Ps, Nbaked, "filterradius", shFilterRadius, "lerp", 1,
                      "irradiance", irradiance);
        Cl = intensity * lightcolor * irradiance;
    }
}
