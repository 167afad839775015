/* fog: RISpec 3.2 standard volume (atmosphere) shader. Exponential
 * attenuation along the ray with characteristic length `distance`. */
volume fog(float distance = 1; color background = 0;)
{
    float d = 1 - exp(-length(I) / distance);
    Ci = mix(Ci, background, d);
    Oi = mix(Oi, color(1, 1, 1), d);
}
