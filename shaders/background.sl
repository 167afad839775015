/* background: RISpec 3.2 standard imager. Composites the image over a
 * constant background colour. */
imager background(color background = 1;)
{
    Ci += (1 - alpha) * background;
    Oi = 1;
    alpha = 1;
}
