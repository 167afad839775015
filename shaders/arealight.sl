/* arealight: a light for AreaLightSource. The renderer runs it at sample
 * points P on the light's geometry (N the geometry's normal there) and
 * averages the samples, so it lights the side N faces like a point light
 * of the same intensity spread over the light's surface. */
light arealight(float intensity = 1;
                color lightcolor = 1;)
{
    illuminate(P, N, PI / 2)
        Cl = intensity * lightcolor / (L . L);
}
