# Real-photo outcome corpus (issue 11): `physlayer eval tests/data/real_scenes.yaml`.
# Photos ship with scikit-image / scikit-learn; "built:" scenes are made from their textures
# with known masks and supports (physlayer_agent/evaluation/built_scenes.py; their objects and
# surfaces come from the builder). Boxes are x0,y0,x1,y1 in image px. Each case's verdict is a
# person's, from looking at the run's contact sheet (right, or failure words); verdict_commit
# is the commit it was judged at (re-run at 15:30 UTC on 25406f4; the top views again at 17:35
# on f2d6f38, after table friction came in; the side views at 18:00 on 4cbbce2, after the
# side-view scene work; changed and new runs looked at again). Outcome keys: label or id
# (slugified label), $new = inserted.
version: 1
scenes:
  coffee:  # cup with a spoon on a saucer, seen from above
    photo: "skimage:coffee"
    view: top
    objects: {cup: "170,15,415,305", saucer: "75,90,485,392", spoon: "320,62,428,328"}
  motorcycle:  # a garage: the motorcycle in front of a steel shelf with things on it
    photo: "skimage:motorcycle_left"
    view: side
    objects: {motorcycle: "90,100,700,480", yellow bottle: "400,52,420,93", cardboard box: "526,29,596,93",
              white basin: "561,138,623,168"}
    surfaces: {top shelf: "345,93,700,97", middle shelf: "345,168,700,172"}
  rocket:  # a rocket on its launch pad between towers, at dusk
    photo: "skimage:rocket"
    view: side
    objects: {rocket: "300,125,350,420"}
  coins:  # old coins on a dark cloth, from above
    photo: "skimage:coins"
    view: top
    objects: {top coin: "130,25,180,75", left coin: "23,103,68,148", worn coin: "84,104,126,146",
              bright coin: "134,104,177,147", dark coin: "182,102,229,149", middle coin: "243,93,297,147",
              right coin: "313,101,357,145", round coin: "186,166,236,216", small coin: "251,168,299,218",
              big coin: "311,156,379,224"}
  astronaut:  # portrait: flag on the left, a shuttle model on the right
    photo: "skimage:astronaut"
    view: side
    objects: {astronaut: "20,30,400,512", shuttle model: "355,0,460,285"}
  chelsea:  # a tabby cat, close up
    photo: "skimage:chelsea"
    view: side
    objects: {cat: "10,0,400,300"}
  china:  # a temple roof among trees
    photo: "sklearn:china.jpg"
    view: side
    objects: {temple: "0,80,420,427"}
  flower:  # a dahlia in front of leaves
    photo: "sklearn:flower.jpg"
    view: side
    objects: {flower: "170,83,447,360"}
  stack: {photo: "built:stack", view: side}
  row: {photo: "built:row", view: side}
  pyramid: {photo: "built:pyramid", view: side}
  dominoes: {photo: "built:dominoes", view: side}
  balls_shelf: {photo: "built:balls_shelf", view: side}
  book_ball: {photo: "built:book_ball", view: side}
  candle_books: {photo: "built:candle_books", view: side}
  table_top: {photo: "built:table_top", view: top}
cases:
  # -- real photos ----------------------------------------------------------------------
  - {id: coffee-push-cup, scene: coffee, kind: outcome, text: push the cup to the left, task: control, targets: [cup],
     outcome: {cup: {moved: left, min_px: 30}},
     verdict: right, appearance: [GHOST, SMEAR], verdict_note: "slides left over the saucer and comes to rest (table friction); the saucer stays; only the rim is in the mask, the body and handle stay behind", verdict_commit: f2d6f38}
  - {id: coffee-spin-saucer, scene: coffee, kind: outcome, text: spin the saucer clockwise, task: control, targets: [saucer],
     outcome: {saucer: {tips: 45}},
     verdict: right, appearance: [SMEAR], verdict_note: "turns about half a turn in place; the cup and spoon are carried round on it by friction and stay on it; the cup-shaped hole in the saucer cut-out shows the filled-in table", verdict_commit: f2d6f38}
  - {id: coffee-remove-spoon, scene: coffee, kind: outcome, text: remove the spoon, task: remove, targets: [spoon],
     outcome: {spoon: removed, saucer: still},
     verdict: right, appearance: [GHOST, SMEAR], verdict_note: "nothing else moves; part of the handle stays, the hole is a dark blur", verdict_commit: 25406f4}
  - {id: coffee-slide-spoon, scene: coffee, kind: outcome, text: slide the spoon to the right, task: control, targets: [spoon],
     outcome: {spoon: {moved: right, min_px: 30}},
     verdict: right, appearance: [GHOST, SMEAR], verdict_note: "slides right over the saucer rim onto the table and stops; the saucer and cup stay put; dark blocks where the spoon lay", verdict_commit: f2d6f38}
  - {id: coffee-push-saucer, scene: coffee, kind: outcome, text: push the saucer to the right, task: control,
     targets: [saucer], outcome: {saucer: {moved: right, min_px: 20}},
     verdict: right, appearance: [SMEAR], verdict_note: "the saucer moves right at a steady push and the cup and spoon ride along on it; the filled-in table behind is blurred", verdict_commit: f2d6f38}
  - {id: coffee-spin-cup, scene: coffee, kind: outcome, text: spin the cup counterclockwise, task: control, targets: [cup],
     outcome: {cup: {tips: 45}, saucer: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the cup turns in place on the saucer, which stays; the photo is oblique, so the turned rim looks skewed", verdict_commit: f2d6f38}
  - {id: coffee-push-spoon-down, scene: coffee, kind: outcome, text: push the spoon down, task: control, targets: [spoon],
     outcome: {spoon: {moved: down, min_px: 20}, saucer: still},
     verdict: right, appearance: [GHOST, SMEAR], verdict_note: "slides down over the saucer and stops on it; saucer and cup stay; dark blocks where the handle lay", verdict_commit: f2d6f38}
  - {id: moto-push-bottle-off, scene: motorcycle, kind: outcome, text: push the yellow bottle off the shelf, task: control,
     targets: [yellow_bottle], outcome: {yellow bottle: {falls: 40}, cardboard box: still},
     verdict: right, verdict_note: "slides past the shelf's left end and falls to its layer's floor at the motorcycle's base row, beside the rear wheel (a guessed floor, no longer the picture's bottom edge) (looked at again after the support-graph occlusion fix: the basin stands at its shelf's depth behind the motorcycle and no longer lifts 1.4 px)", verdict_commit: 405ba84}
  - {id: moto-remove-box, scene: motorcycle, kind: outcome, text: remove the cardboard box, task: remove,
     targets: [cardboard_box], outcome: {cardboard box: removed, yellow bottle: still, white basin: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the box goes, the bottle and basin stay (looked at again after the support-graph occlusion fix: the basin stands at its shelf's depth behind the motorcycle and no longer lifts 1.4 px)", verdict_commit: 405ba84}
  - {id: moto-drop-ball-box, scene: motorcycle, kind: outcome, text: drop a ball on the cardboard box, task: insert,
     outcome: {$new: {lands_on: cardboard box}, yellow bottle: still},
     verdict: right, verdict_note: "dropped from the picture's top over the box's flat top, lands and stays (rolling resistance); it rests ~3 px above the drawn top (the box's t0 lift off the shelf) (looked at again after the support-graph occlusion fix: the basin stands at its shelf's depth behind the motorcycle and no longer lifts 1.4 px)", verdict_commit: 1fc9fae}
  - {id: moto-push-basin, scene: motorcycle, kind: outcome, text: push the white basin to the left, task: control,
     targets: [white_basin], outcome: {white basin: {moved: left, min_px: 30}},
     verdict: right, appearance: [BAD-MASK, SMEAR], verdict_note: "after the support-graph occlusion fix the basin is at its shelf's depth, behind the motorcycle (before it shared the motorcycle's layer and slid over its headlight): it slides 126 px left along the middle shelf and stops on it; once it moves it is hidden behind the motorcycle's over-wide mask, which covers the shelf behind the handlebar, so the video shows it vanish and a grey smeared patch where it stood", verdict_commit: 405ba84}
  - {id: moto-push-motorcycle, scene: motorcycle, kind: outcome, text: gently push the motorcycle to the right, task: control,
     targets: [motorcycle], outcome: {motorcycle: {moved: right, min_px: 30}, yellow bottle: still},
     verdict: right, appearance: [GHOST, SMEAR], verdict_note: "rolls a little to the right; a dark silhouette stays where it stood (looked at again after the support-graph occlusion fix: the basin stands at its shelf's depth behind the motorcycle and no longer lifts 1.4 px)", verdict_commit: 405ba84}
  - {id: rocket-launch, scene: rocket, kind: outcome, text: launch the rocket, task: control, targets: [rocket],
     outcome: {rocket: {moved: up, min_px: 40}},
     verdict: right, appearance: [GHOST], verdict_note: "a steady burn: it lifts off slowly, speeds up and leaves through the top; a faint copy stays on the pad", verdict_commit: 4cbbce2}
  - {id: rocket-push, scene: rocket, kind: outcome, text: push the rocket to the left, task: control, targets: [rocket],
     outcome: {rocket: {moved: left, min_px: 30}},
     verdict: right, appearance: [GHOST], verdict_note: "the tall rocket tips over to the left onto the pad; a faint copy of its top stays in the sky", verdict_commit: 25406f4}
  - {id: rocket-drop-ball, scene: rocket, kind: outcome, text: drop a ball on the rocket, task: insert,
     outcome: {$new: {lands_on: rocket}},
     verdict: [NONSENSE, LEFT-FRAME], appearance: [BAD-MASK], verdict_note: "looked at closely: the mask misses the nose cone, so the ball falls through it; before, it stopped on the cone's face (a steep face: that was no rest); now the mask's top has no flat spot wide enough, so it hits the fairing's shoulder, glances off and rolls out at the right. The checks fail", verdict_commit: 1fc9fae}
  - {id: coins-push-big, scene: coins, kind: outcome, text: push the biggest coin to the left, task: control, targets: [big_coin],
     outcome: {big coin: {moved: left, min_px: 20}, top coin: still},
     verdict: right, appearance: [GHOST], verdict_note: "slides left, nudges the small coin, both stop (table friction); a faint copy stays where it lay", verdict_commit: f2d6f38}
  - {id: coins-flick-row, scene: coins, kind: outcome, text: flick the leftmost coin to the right, task: control,
     targets: [left_coin], outcome: {left coin: {moved: right, min_px: 15}, top coin: still},
     verdict: right, appearance: [SMEAR], verdict_note: "a short chain along the row, each coin nudging the next, all stop", verdict_commit: f2d6f38}
  - {id: coins-remove-top, scene: coins, kind: outcome, text: remove the top coin, task: remove, targets: [top_coin],
     outcome: {top coin: removed, big coin: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the coin goes, nothing else moves", verdict_commit: 25406f4}
  - {id: coins-spin-big, scene: coins, kind: outcome, text: spin the biggest coin counterclockwise, task: control,
     targets: [big_coin], outcome: {big coin: {tips: 45}, top coin: still},
     verdict: right, verdict_note: "turns in place and slows to a stop", verdict_commit: f2d6f38}
  - {id: coins-push-middle-left, scene: coins, kind: outcome, text: push the middle coin to the left, task: control,
     targets: [middle_coin], outcome: {middle coin: {moved: left, min_px: 15}, top coin: still},
     verdict: right, appearance: [GHOST], verdict_note: "slides left into the dark coin, which moves a little; both stop; a faint copy stays behind", verdict_commit: f2d6f38}
  - {id: coins-spin-small, scene: coins, kind: outcome, text: spin the small coin clockwise, task: control,
     targets: [small_coin], outcome: {small coin: {tips: 45}, top coin: still},
     verdict: right, verdict_note: "turns in place and slows to a stop; the top coin stays", verdict_commit: f2d6f38}
  - {id: coins-push-dark-down, scene: coins, kind: outcome, text: push the dark coin down, task: control,
     targets: [dark_coin], outcome: {dark coin: {moved: down, min_px: 15}, top coin: still},
     verdict: right, appearance: [SMEAR], verdict_note: "slides down between the rows and stops short of the round coin", verdict_commit: f2d6f38}
  - {id: astronaut-drop-ball, scene: astronaut, kind: outcome, text: drop a ball on the astronaut, task: insert,
     outcome: {$new: {lands_on: astronaut}},
     verdict: right, appearance: [SMEAR, BAD-MASK], verdict_note: "lands on the flat of her hair's top (the planner picks the flattest spot) and stays still; it sinks ~6 px into the hair's fringe, which the mask misses", verdict_commit: 1fc9fae}
  - {id: astronaut-remove-shuttle, scene: astronaut, kind: outcome, text: remove the shuttle model, task: remove,
     targets: [shuttle_model], outcome: {shuttle model: removed, astronaut: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the model goes, she stays", verdict_commit: 25406f4}
  - {id: astronaut-push-shuttle, scene: astronaut, kind: outcome, text: push the shuttle model to the right, task: control,
     targets: [shuttle_model], outcome: {shuttle model: {moved: right, min_px: 20}, astronaut: still},
     verdict: right, appearance: [GHOST], verdict_note: "slides a little to the right", verdict_commit: 25406f4}
  - {id: chelsea-push-cat, scene: chelsea, kind: outcome, text: push the cat to the right, task: control, targets: [cat],
     outcome: {cat: {moved: right, min_px: 20}},
     verdict: right, appearance: [SMEAR], verdict_note: "the whole cat shifts right", verdict_commit: 25406f4}
  - {id: chelsea-drop-ball, scene: chelsea, kind: outcome, text: drop a tennis ball on the cat, task: insert,
     outcome: {$new: {lands_on: cat}},
     verdict: [FROZEN], verdict_note: "the cat's top is the picture's top edge everywhere: the tennis ball lands above the frame and is never seen (the planner notes it; the checks say it ends outside the picture)", verdict_commit: 1fc9fae}
  - {id: china-drop-rock, scene: china, kind: outcome, text: drop a rock on the temple, task: insert,
     outcome: {$new: {lands_on: temple}},
     verdict: [NONSENSE], appearance: [SMEAR], verdict_note: "looked at closely: the rock falls past the finial through the top roof tier (outside the case's box, which cuts the temple at y=80) and stops on the steep upper roof's tiles, held by the cut line of the mask; a rock there would tumble down the roof. The checks cannot see it (the mask's top is flat there): fix the box or the mask", verdict_commit: 1fc9fae}
  - {id: flower-drop-ball, scene: flower, kind: outcome, text: drop a ball on the flower, task: insert,
     outcome: {$new: {lands_on: flower}},
     verdict: right, verdict_note: "lands on the flat crown of the top petal and stays (petals hold it); the flower does not move", verdict_commit: 1fc9fae}
  - {id: flower-remove, scene: flower, kind: outcome, text: remove the flower, task: remove, targets: [flower],
     outcome: {flower: removed},
     verdict: right, appearance: [SMEAR], verdict_note: "the flower goes; the hole is a radial blur", verdict_commit: 25406f4}
  # -- built scenes -----------------------------------------------------------------------
  - {id: stack-push-top, scene: stack, kind: outcome, text: push the top block to the left, task: control,
     targets: [top_block], outcome: {top block: {moved: left, min_px: 30}, bottom block: still, ball: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the top block is pushed off to the left and lands on the floor; the others stay", verdict_commit: 25406f4}
  - {id: stack-remove-bottom, scene: stack, kind: outcome, text: remove the bottom block, task: remove,
     targets: [bottom_block], outcome: {bottom block: removed, middle block: {falls: 30}, top block: {falls: 30}, ball: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the middle block drops to the floor and the top block drops onto it", verdict_commit: 25406f4}
  - {id: stack-drop-ball, scene: stack, kind: outcome, text: drop a ball on the top block, task: insert,
     outcome: {$new: {lands_on: top block}, ball: still},
     verdict: right, verdict_note: "the ball lands on the top block and stays", verdict_commit: 1fc9fae}
  - {id: stack-roll-ball, scene: stack, kind: outcome, text: roll the ball to the right, task: control, targets: [ball],
     outcome: {ball: {moved: right, min_px: 30}, bottom block: still, top block: still},
     verdict: right, verdict_note: "rolls right and stops by the wall", verdict_commit: 25406f4}
  - {id: row-push-first, scene: row, kind: outcome, text: push the leftmost block to the right, task: control, targets: [block_1],
     outcome: {block 1: {moved: right, min_px: 10}},
     verdict: right, verdict_note: "block 1 pushes blocks 2 and 3 along the table; no overlap", verdict_commit: 4cbbce2}
  - {id: row-remove-middle, scene: row, kind: outcome, text: remove the middle block, task: remove, targets: [block_2],
     outcome: {block 2: removed, block 1: still, block 3: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the neighbours stay", verdict_commit: 25406f4}
  - {id: row-push-off, scene: row, kind: outcome, text: push the rightmost block off the table, task: control, targets: [block_3],
     outcome: {block 3: {falls: 40}, block 1: still},
     verdict: right, verdict_note: "slides off the table's end and falls out to the right, as asked", verdict_commit: 25406f4}
  - {id: pyramid-remove-top, scene: pyramid, kind: outcome, text: remove the top block, task: remove, targets: [block_6],
     outcome: {block 6: removed, block 1: still, block 4: still, block 5: still},
     verdict: right, verdict_note: "nothing else moves", verdict_commit: 25406f4}
  - {id: pyramid-remove-corner, scene: pyramid, kind: outcome, text: remove the leftmost block, task: remove, targets: [block_1],
     outcome: {block 1: removed, block 4: {max_drop: 20}, block 3: still},
     verdict: right, verdict_note: "block 4 (its centre of mass at block 2's edge) tips off to the left onto the floor; block 6 stays on block 5", verdict_commit: 4cbbce2}
  - {id: pyramid-drop-ball, scene: pyramid, kind: outcome, text: drop a ball on the top block, task: insert,
     outcome: {$new: {lands_on: block 6}, block 1: still},
     verdict: right, verdict_note: "lands on the top block and stays", verdict_commit: 1fc9fae}
  - {id: pyramid-push-base, scene: pyramid, kind: outcome, text: push the rightmost block to the right, task: control, targets: [block_3],
     outcome: {block 3: {moved: right, min_px: 20}, block 1: still},
     verdict: right, verdict_note: "the corner block slides out; the blocks it held tumble down to the right", verdict_commit: 25406f4}
  - {id: dominoes-push-first, scene: dominoes, kind: outcome, text: push the leftmost domino to the right, task: control,
     targets: [domino_1], outcome: {domino 1: {moved: right, min_px: 20}, domino 5: still},
     verdict: right, verdict_note: "slides upright into domino 2 (friction 0.4 x 0.5 = 0.2 < width/height 0.23: no tipping)", verdict_commit: 25406f4}
  - {id: dominoes-knock-first, scene: dominoes, kind: outcome, text: knock over the leftmost domino, task: control, targets: [domino_1],
     outcome: {domino 1: {tips: 30}},
     verdict: right, verdict_note: "all five fall in a chain to the right", verdict_commit: 25406f4}
  - {id: dominoes-remove-third, scene: dominoes, kind: outcome, text: remove the middle domino, task: remove, targets: [domino_3],
     outcome: {domino 3: removed, domino 2: still, domino 4: still},
     verdict: right, appearance: [SMEAR], verdict_note: "nothing else moves", verdict_commit: 25406f4}
  - {id: balls-roll-off-end, scene: balls_shelf, kind: outcome, text: roll the rightmost ball to the right, task: control,
     targets: [ball_3], outcome: {ball 3: {moved: right, min_px: 40}, ball 1: still},
     verdict: right, verdict_note: "rolls past the shelf's end, falls to the floor, rolls on", verdict_commit: 25406f4}
  - {id: balls-push-first, scene: balls_shelf, kind: outcome, text: push the leftmost ball to the right, task: control, targets: [ball_1],
     outcome: {ball 1: {moved: right, min_px: 20}},
     verdict: right, verdict_note: "ball 1 knocks ball 2 into ball 3", verdict_commit: 25406f4}
  - {id: balls-remove-middle, scene: balls_shelf, kind: outcome, text: remove the middle ball, task: remove, targets: [ball_2],
     outcome: {ball 2: removed, ball 1: still, ball 3: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the others stay", verdict_commit: 25406f4}
  - {id: bookball-push-book, scene: book_ball, kind: outcome, text: push the book to the right, task: control, targets: [book],
     outcome: {book: {moved: right, min_px: 20}},
     verdict: right, verdict_note: "slides right, stops short of the ball", verdict_commit: 25406f4}
  - {id: bookball-roll-ball, scene: book_ball, kind: outcome, text: roll the ball to the left, task: control, targets: [ball],
     outcome: {ball: {moved: left, min_px: 20}},
     verdict: right, verdict_note: "rolls left into the book and nudges it", verdict_commit: 25406f4}
  - {id: bookball-drop-on-book, scene: book_ball, kind: outcome, text: drop a rubber ball on the book, task: insert,
     outcome: {$new: {lands_on: book}, ball: still},
     verdict: right, verdict_note: "lands on the book and stays", verdict_commit: 1fc9fae}
  - {id: candle-remove-blue, scene: candle_books, kind: outcome, text: remove the blue book, task: remove, targets: [blue_book],
     outcome: {blue book: removed, candle: {falls: 15}, red book: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the candle drops onto the red book, topples and lies on it", verdict_commit: 4cbbce2}
  - {id: candle-remove-red, scene: candle_books, kind: outcome, text: remove the red book, task: remove, targets: [red_book],
     outcome: {red book: removed, blue book: {falls: 15}, candle: {falls: 15}},
     verdict: right, appearance: [SMEAR], verdict_note: "the blue book drops to the table, the candle drops with it and stands", verdict_commit: 25406f4}
  - {id: candle-push, scene: candle_books, kind: outcome, text: push the candle to the left, task: control, targets: [candle],
     outcome: {candle: {moved: left, min_px: 15}, red book: still},
     verdict: right, verdict_note: "slides left on the blue book and stops on it (a push, not 'off')", verdict_commit: 4cbbce2}
  - {id: tabletop-push-cup, scene: table_top, kind: outcome, text: push the cup to the right, task: control, targets: [cup],
     outcome: {cup: {moved: right, min_px: 30}, big coin: still},
     verdict: right, appearance: [SMEAR], verdict_note: "slides right, slows and stops (table friction); the coins stay", verdict_commit: f2d6f38}
  - {id: tabletop-remove-coin, scene: table_top, kind: outcome, text: remove the smallest coin, task: remove, targets: [coin],
     outcome: {coin: removed, cup: still},
     verdict: right, verdict_note: "nothing else moves", verdict_commit: 25406f4}
  - {id: tabletop-spin-big-coin, scene: table_top, kind: outcome, text: spin the biggest coin clockwise, task: control,
     targets: [big_coin], outcome: {big coin: {tips: 45}, cup: still},
     verdict: right, verdict_note: "turns in place and slows to a stop", verdict_commit: f2d6f38}
  - {id: tabletop-push-big-coin, scene: table_top, kind: outcome, text: gently push the big coin to the left, task: control,
     targets: [big_coin], outcome: {big coin: {moved: left, min_px: 20}, coin: still},
     verdict: right, verdict_note: "gently slides left a short way and stops; the cup and small coin stay", verdict_commit: f2d6f38}
  - {id: tabletop-spin-cup, scene: table_top, kind: outcome, text: spin the cup counterclockwise, task: control,
     targets: [cup], outcome: {cup: {tips: 45}, big coin: still},
     verdict: right, verdict_note: "turns in place and slows to a stop; the coins stay", verdict_commit: f2d6f38}
  # -- inserts added with the insert fixes (p2-insert), written before they were run ------
  - {id: moto-drop-tennis-basin, scene: motorcycle, kind: outcome, text: drop a tennis ball on the white basin, task: insert,
     outcome: {$new: {lands_on: white basin}, cardboard box: still},
     verdict: [FROZEN], appearance: [BAD-MASK], verdict_note: "re-judged by the coordinator from the sheet and frame crops: after the support-graph occlusion fix the ball falls in the basin's (back) layer, drops 18 px onto the basin, rolls off it onto the middle shelf and stops -- but the whole time it is hidden behind the motorcycle's over-wide mask (it covers the shelf behind the handlebar), so the video shows nothing happen; the checks now fail it (stays_visible: hidden behind 'motorcycle')", verdict_commit: 5e232f4}
  - {id: astronaut-drop-golf-shuttle, scene: astronaut, kind: outcome, text: drop a golf ball on the shuttle model, task: insert,
     outcome: {$new: {lands_on: shuttle model}, astronaut: still},
     verdict: [LEFT-FRAME], verdict_note: "the model's visible top has no flat spot for it (the booster's nose, the tank cut by the frame): dropped on the booster's right shoulder, it glances off as a golf ball would and falls out of the picture at the right; the model stays (before: wedged on the nose in the notch against the tank, now caught by the rest check)", verdict_commit: 1fc9fae}
  - {id: rocket-drop-apple, scene: rocket, kind: outcome, text: drop an apple on the rocket, task: insert,
     outcome: {$new: {lands_on: rocket}, rocket: still},
     verdict: [NONSENSE, LEFT-FRAME], appearance: [BAD-MASK], verdict_note: "looked at closely: the mask misses the nose cone, so the apple falls through it; before, it stopped on the cone's face (a steep face: that was no rest); now the mask's top has no flat spot wide enough, so it hits the fairing's shoulder, glances off and rolls out at the right. The checks fail", verdict_commit: 1fc9fae}
  - {id: flower-drop-pebble, scene: flower, kind: outcome, text: drop a pebble on the flower, task: insert,
     outcome: {$new: {lands_on: flower}, flower: still},
     verdict: right, verdict_note: "the pebble lands on the flat crown of the top petal and stays", verdict_commit: 1fc9fae}
  - {id: china-drop-tennis, scene: china, kind: outcome, text: drop a tennis ball on the temple, task: insert,
     outcome: {$new: {lands_on: temple}, temple: still},
     verdict: [NONSENSE], appearance: [SMEAR], verdict_note: "looked at closely: the ball falls past the finial through the top roof tier (outside the case's box, which cuts the temple at y=80) and stops on the steep upper roof's tiles, held by the cut line of the mask; a tennis ball there would roll down the roof. The checks cannot see it (the mask's top is flat there): fix the box or the mask", verdict_commit: 1fc9fae}
  - {id: candle-drop-rock-red, scene: candle_books, kind: outcome, text: drop a rock on the red book, task: insert,
     outcome: {$new: {lands_on: red book}, candle: still},
     verdict: right, verdict_note: "the rock lands on the red book's free right end (the blue book covers the rest) and tumbles off onto the table; the books and candle stay", verdict_commit: 1fc9fae}
  - {id: row-drop-brick, scene: row, kind: outcome, text: drop a brick on the middle block, task: insert,
     outcome: {$new: {lands_on: block 2}, block 1: still},
     verdict: right, verdict_note: "the brick lands on the middle block and stays; the blocks give a few px under it", verdict_commit: 1fc9fae}
  - {id: balls-drop-marble, scene: balls_shelf, kind: outcome, text: drop a marble on the leftmost ball, task: insert,
     outcome: {$new: {lands_on: ball 1}, ball 3: still},
     verdict: right, verdict_note: "a ball's top holds nothing: the marble lands on the right shoulder of ball 1, bounces off to the right onto the shelf and stops against ball 2; ball 1 rolls 11 px left from the hit", verdict_commit: 1fc9fae}
  - {id: coffee-drop-sugar, scene: coffee, kind: outcome, text: drop a sugar cube on the saucer, task: insert,
     outcome: {$new: {lands_on: saucer}, cup: still},
     verdict: right, verdict_note: "the sugar cube is put on the saucer's free rim below the cup and stays; nothing moves", verdict_commit: 69d7ddd}
  - {id: tabletop-drop-coin-cup, scene: table_top, kind: outcome, text: drop a coin on the cup, task: insert,
     outcome: {$new: {lands_on: cup}, big coin: still},
     verdict: right, verdict_note: "the coin is put on the cup and stays; seen from above it is drawn as a small domed disc", verdict_commit: 69d7ddd}
  # -- new side-view runs (issue 11, side-view part), written before the settle tuning -----
  - {id: moto-push-box-off, scene: motorcycle, kind: outcome, text: push the cardboard box off the shelf, task: control,
     targets: [cardboard_box], outcome: {cardboard box: {falls: 40}, white basin: still},
     verdict: right, verdict_note: "slides right off the shelf's end and out of the picture as it starts to fall (the shelf ends 41 px before the edge) (looked at again after the support-graph occlusion fix: the basin stands at its shelf's depth behind the motorcycle and no longer lifts 1.4 px)", verdict_commit: 405ba84}
  - {id: row-push-last-left, scene: row, kind: outcome, text: push the rightmost block to the left, task: control,
     targets: [block_3], outcome: {block 3: {moved: left, min_px: 10}},
     verdict: right, verdict_note: "block 3 shoves blocks 2 and 1 left along the table and stops short of them", verdict_commit: 4cbbce2}
  - {id: stack-remove-middle, scene: stack, kind: outcome, text: remove the middle block, task: remove,
     targets: [middle_block], outcome: {middle block: removed, top block: {falls: 30}, bottom block: still, ball: still},
     verdict: right, appearance: [SMEAR], verdict_note: "the top block drops onto the bottom block; the ball stays", verdict_commit: 4cbbce2}
  - {id: dominoes-push-last, scene: dominoes, kind: outcome, text: push the rightmost domino to the left, task: control,
     targets: [domino_5], outcome: {domino 5: {moved: left, min_px: 20}},
     verdict: right, verdict_note: "slides left into domino 4 and stops against it, both upright", verdict_commit: 4cbbce2}
  - {id: balls-roll-first-left, scene: balls_shelf, kind: outcome, text: roll the leftmost ball to the left, task: control,
     targets: [ball_1], outcome: {ball 1: {moved: left, min_px: 20}, ball 3: still},
     verdict: right, verdict_note: "rolls left and stops on the shelf; the others stay", verdict_commit: 4cbbce2}
  - {id: bookball-push-ball-off, scene: book_ball, kind: outcome, text: push the ball off the shelf, task: control,
     targets: [ball], outcome: {ball: {falls: 40}, book: still},
     verdict: right, verdict_note: "rolls off the shelf's right end, falls to the floor by the wall and rolls out of the picture ('off' allows it)", verdict_commit: 4cbbce2}
  - {id: candle-tip, scene: candle_books, kind: outcome, text: tip the candle over, task: control, targets: [candle],
     outcome: {candle: {tips: 30}, red book: still},
     verdict: right, verdict_note: "the candle tips over to the right, falls off the books and lies on the table", verdict_commit: 4cbbce2}
  - {id: pyramid-push-top, scene: pyramid, kind: outcome, text: push the top block to the left, task: control,
     targets: [block_6], outcome: {block 6: {moved: left, min_px: 20}, block 1: still},
     verdict: right, verdict_note: "block 6 slides left and stays level on block 4, overhanging it", verdict_commit: 4cbbce2}
