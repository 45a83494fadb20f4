"""The online study's pages: plain HTML with inline CSS and script (no CDN, works offline).

Every page is one column at most 34 rem wide, buttons a thumb's height, so that it reads on a
phone as on a desktop. Every page's ``<body>`` says which page it is (``data-page``) and the
interaction page says when its choices open (``data-ready="1"``), for the browser tests and the
simulated respondents. Every value from a file or a participant is HTML-escaped.
"""

from __future__ import annotations

import json
from html import escape
from typing import Any

from robosuite_sa.online.motion import Motion, percent
from robosuite_sa.online.settings import COLOURS, OnlineSetting

__all__ = [
    "done_page",
    "error_page",
    "ineligible_page",
    "instructions_page",
    "interaction_page",
    "landing_page",
    "qualify_page",
    "questionnaire_page",
]

_CSS = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;
 background:#f4f4f2;color:#222;line-height:1.45}
main{max-width:34rem;margin:0 auto;padding:1rem}
h1{font-size:1.35rem;margin:.4rem 0 .8rem}
p{margin:.5rem 0}
.progress{color:#666;font-size:.9rem}
button{display:block;width:100%;min-height:3rem;margin:.5rem 0;padding:.6rem;font-size:1.05rem;
 border:1px solid #888;border-radius:.5rem;background:#fff;cursor:pointer}
button.primary{background:#2b6cb0;color:#fff;border-color:#2b6cb0}
button:disabled{opacity:.45;cursor:default}
.stage{position:relative;width:100%;max-width:30rem;margin:.5rem auto;aspect-ratio:1/1}
canvas{width:100%;height:100%;display:block;border-radius:.5rem;background:#d9c7a7}
.pct{position:absolute;transform:translate(-50%,-50%);background:rgba(255,255,255,.9);
 border-radius:.3rem;padding:0 .3rem;font-weight:600;font-size:.95rem;pointer-events:none}
.pct.lead{background:#222;color:#fff}
fieldset{border:1px solid #bbb;border-radius:.5rem;margin:.8rem 0;padding:.6rem}
.likert{display:flex;justify-content:space-between;gap:.2rem}
.likert label{flex:1;text-align:center;font-size:.85rem}
.likert input{display:block;margin:.2rem auto;width:1.4rem;height:1.4rem}
.anchors{display:flex;justify-content:space-between;font-size:.8rem;color:#555}
"""


def _page(title: str, page: str, body: str, extra: str = "") -> str:
    return (
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width,initial-scale=1'>"
        f"<title>{escape(title)}</title><style>{_CSS}</style></head>"
        f"<body data-page='{escape(page)}'{extra}><main>{body}</main></body></html>"
    )


def _form(step: int, inner: str) -> str:
    return (
        f"<form method='post' id='answer'><input type='hidden' name='step' value='{step}'>"
        f"{inner}</form>"
        "<script>document.getElementById('answer').addEventListener('submit',function(e){"
        "var b=this.querySelectorAll('button');setTimeout(function(){"
        "b.forEach(function(x){x.disabled=true})},0)});</script>"
    )


def landing_page() -> str:
    """The server's root: what it is, and nothing about anyone's answers."""
    return _page(
        "Robot study",
        "landing",
        "<h1>A short study about a helpful robot</h1><p>Please open the link you were sent. "
        "To take part without one, <a href='/start'>start here</a>.</p>",
    )


def error_page(status: int, message: str) -> str:
    """A clear page for a refused request (4xx)."""
    return _page(
        "Cannot show this page",
        "error",
        f"<h1>Cannot show this page</h1><p>{escape(message)}</p><p class='progress'>"
        f"(HTTP {status})</p>",
        f" data-status='{status}'",
    )


def instructions_page(step: int, goal: str, interactions: int) -> str:
    """What the participant will do."""
    return _page(
        "Instructions",
        "instructions",
        "<h1>Instructions</h1>"
        "<p>A robot arm helps you reach an object on a table, seen from above. In each of "
        f"the {interactions} short rounds you watch the beginning of the robot's motion. "
        "In some rounds the robot also shows, beside each object, how sure it is that you "
        "want that one.</p>"
        f"<p>Your goal is always the <strong id='goal-name'>{escape(goal)}</strong>.</p>"
        "<p>After the motion, choose: steer the robot toward an object yourself, or let "
        "the robot continue on its own.</p>"
        + _form(step, "<button class='primary' name='choice' value='continue'>Begin</button>"),
    )


def qualify_page(step: int, options: list[str]) -> str:
    """The qualifying question: which object is the goal."""
    buttons = "".join(
        f"<button name='choice' value='{escape(o)}'>{escape(o)}</button>" for o in options
    )
    return _page(
        "A question",
        "qualify",
        "<h1>Before we begin</h1><p>Which object do you want the robot to reach in every "
        "round?</p>" + _form(step, buttons),
    )


def interaction_page(
    step: int,
    number: int,
    total: int,
    setting: OnlineSetting,
    motion: Motion,
    show_belief: bool,
    animation_ms: int,
) -> str:
    """One round: the robot's motion on a canvas, the belief only with the interface, then
    the choices."""
    objects = [
        {
            "name": o.name,
            "shape": o.shape,
            "colour": COLOURS[o.colour],
            "x": o.position[0],
            "y": o.position[1],
        }
        for o in setting.objects
    ]
    data: dict[str, Any] = {
        "objects": objects,
        "positions": motion.to_dict()["positions"],
        "percents": [[percent(b) for b in row] for row in motion.beliefs] if show_belief else None,
        "duration": animation_ms,
    }
    labels = "".join(
        f"<span class='pct' data-object='{escape(o.name)}'></span>" for o in setting.objects
    )
    choices = "<button class='primary' name='choice' value='continue' disabled>Let the robot " + (
        "continue</button>"
    )
    choices += "".join(
        f"<button name='choice' value='steer:{escape(o.name)}' disabled>Steer toward the "
        f"{escape(o.name)}</button>"
        for o in setting.objects
    )
    heading = (
        "The robot shows what it believes" if show_belief else "Watch where the robot is going"
    )
    body = (
        f"<p class='progress'>Round {number} of {total}</p><h1>{heading}</h1>"
        f"<div class='stage'><canvas id='table' width='600' height='600'></canvas>"
        f"{labels if show_belief else ''}</div>"
        + _form(
            step,
            "<input type='hidden' name='response_ms' id='response_ms' value=''>" + choices,
        )
        + f"<script id='motion' type='application/json'>{_json(data)}</script>"
        + f"<script>{_ANIMATION}</script>"
    )
    extra = f" data-ready='0' data-interface='{'1' if show_belief else '0'}'"
    return _page(f"Round {number}", "interaction", body, extra)


def _json(data: Any) -> str:
    """JSON safe inside a ``<script>`` element."""
    return json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")


# The animation: the table spans [-0.5, 0.5] m on both axes, y away from the viewer (up on the
# canvas). Robot: a dark disc with its trail. window.sa exposes the frame shown and the map
# from metres to canvas pixels, for the tests.
_ANIMATION = r"""
(function(){
var d=JSON.parse(document.getElementById('motion').textContent);
var c=document.getElementById('table'),g=c.getContext('2d'),W=c.width;
function px(x,y){return [(x+0.5)*W,(0.5-y)*W];}
function shape(o){var p=px(o.x,o.y),r=W*0.045;g.fillStyle=o.colour;g.beginPath();
 if(o.shape==='square'){g.rect(p[0]-r,p[1]-r,2*r,2*r);}
 else if(o.shape==='circle'){g.arc(p[0],p[1],r,0,2*Math.PI);}
 else if(o.shape==='triangle'){g.moveTo(p[0],p[1]-r*1.15);g.lineTo(p[0]+r*1.15,p[1]+r*.85);
  g.lineTo(p[0]-r*1.15,p[1]+r*.85);g.closePath();}
 else {g.moveTo(p[0],p[1]-r*1.2);g.lineTo(p[0]+r*1.2,p[1]);g.lineTo(p[0],p[1]+r*1.2);
  g.lineTo(p[0]-r*1.2,p[1]);g.closePath();}
 g.fill();}
var labels=document.querySelectorAll('.pct');
function draw(i){g.clearRect(0,0,W,W);g.fillStyle='#d9c7a7';g.fillRect(0,0,W,W);
 d.objects.forEach(shape);
 g.strokeStyle='rgba(30,30,30,.55)';g.lineWidth=W*0.008;g.beginPath();
 for(var k=0;k<=i;k++){var q=px(d.positions[k][0],d.positions[k][1]);
  if(k===0){g.moveTo(q[0],q[1]);}else{g.lineTo(q[0],q[1]);}}
 g.stroke();
 var p=px(d.positions[i][0],d.positions[i][1]);g.fillStyle='#1a1a1a';g.beginPath();
 g.arc(p[0],p[1],W*0.03,0,2*Math.PI);g.fill();
 if(d.percents){var row=d.percents[i],top=0;for(var j=0;j<row.length;j++){if(row[j]>row[top])top=j;}
  labels.forEach(function(el,j){var o=d.objects[j],q=px(o.x,o.y);
   el.style.left=(100*q[0]/W)+'%';el.style.top=(100*(q[1]-W*0.085)/W)+'%';
   el.textContent=row[j]+'%';el.className='pct'+(j===top?' lead':'');});}
 window.sa={frame:i,px:function(x,y){return px(x,y);},frames:d.positions.length};}
window.saDraw=draw;
var n=d.positions.length,t0=null;
function ready(){document.body.setAttribute('data-ready','1');
 document.querySelectorAll('button').forEach(function(b){b.disabled=false;});
 var opened=performance.now();
 document.getElementById('answer').addEventListener('submit',function(){
  document.getElementById('response_ms').value=Math.round(performance.now()-opened);});}
function tick(now){if(t0===null)t0=now;var f=Math.min(1,(now-t0)/Math.max(d.duration,1));
 draw(Math.round(f*(n-1)));if(f<1){requestAnimationFrame(tick);}else{ready();}}
draw(0);requestAnimationFrame(tick);
})();
"""


def questionnaire_page(step: int, intro: str, items: list[Any], scale: Any) -> str:
    """The study's Likert items (the questionnaire's ``session`` items), all on one page."""
    blocks = []
    for item in items:
        points = "".join(
            f"<label><input type='radio' name='{escape(item.id)}' value='{v}' required>{v}</label>"
            for v in range(1, scale.points + 1)
        )
        blocks.append(
            f"<fieldset data-item='{escape(item.id)}'><legend>{escape(item.text)}</legend>"
            f"<div class='likert'>{points}</div><div class='anchors'><span>"
            f"{escape(scale.low)}</span><span>{escape(scale.high)}</span></div></fieldset>"
        )
    return _page(
        "Questions",
        "questionnaire",
        f"<h1>Last questions</h1><p>{escape(intro)}</p>"
        + _form(
            step,
            "".join(blocks) + "<button class='primary' name='choice' value='submit'>Send</button>",
        ),
    )


def done_page() -> str:
    """The end."""
    return _page(
        "Thank you",
        "done",
        "<h1>Thank you</h1><p>Your answers are saved. You can close this page.</p>",
    )


def ineligible_page() -> str:
    """The end for a participant who failed the qualifying question."""
    return _page(
        "Thank you",
        "ineligible",
        "<h1>Thank you</h1><p>That was not the object named in the instructions, so this "
        "study cannot use your answers. You can close this page.</p>",
    )
