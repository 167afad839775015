/* shSunLight: the sun of a lat-long map in shpass' hybrid (a "latlong"
 * light with trace_sun): a distant light towards `direction` whose shadow
 * is one ray a shading point (shadow "raytrace"), as shrelight --trace-sun
 * traces per point. shpass writes one per distinct direction of the
 * samples over the sun's extent, each with its samples' share of the sun's
 * irradiance, so the penumbra has the map's sun size; the rest of the map
 * comes through SH (shEnvLight).
 *   direction   towards the sun ("shader" space; shpass gives world)
 *   maxdist     the sun's distance for the shadow ray
 */
light shSunLight(
    float intensity = 1;
    color lightcolor = 1;
    vector direction = vector "shader" (0, 0, 1);
    float bias = 0.01;
    float maxdist = 1e6;)
{
    solar(-direction, 0) {
        float shadowed = shadow("raytrace", Ps, "bias", bias, "maxdist", maxdist);
        Cl = intensity * lightcolor * (1 - shadowed);
    }
}
