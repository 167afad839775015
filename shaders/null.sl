/* null: RISpec 3.2 standard shader that does nothing (leaves Ci and Oi as
 * the renderer initialised them). */
surface null()
{
}
