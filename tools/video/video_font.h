/* The 5 x 7 pixel font of lindy-video's text: upper-case letters, digits and
 * the punctuation of its status lines. */
#ifndef LINDY_TOOLS_VIDEO_FONT_H
#define LINDY_TOOLS_VIDEO_FONT_H

#include <stdint.h>

#define LINDY_FONT_W 5
#define LINDY_FONT_H 7
#define LINDY_FONT_ADVANCE 6 /**< glyph plus one column of space */

/**
 * The glyph of ch (lower case as upper case): 7 rows, the top first, bit 4
 * of a row its leftmost pixel. A character the font lacks gets a box, space
 * and control characters nothing. Returns 1 when the font has ch.
 */
int lindy_font_glyph(char ch, uint8_t rows[LINDY_FONT_H]);

#endif
