/* constant: RISpec 3.2 standard surface. The surface colour, unlit. */
surface constant()
{
    Oi = Os;
    Ci = Os * Cs;
}
