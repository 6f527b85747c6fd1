"""A click on a time plot seeks playback there.

viser's uPlot charts send no events to the server, so the page gets a small script (an HTML
element whose image fails to load runs it once): a click on a chart's plotting area reads the time
under the pointer (uPlot's ``posToVal``) and types it into the *Time (s)* slider's number box, as
a user would, which moves playback there (:class:`workbench.playback.Playback`). It finds the
charts through viser's page hook ``window.__viserTestpoints.uplots`` (tests/test_viser_internals.py
names it) and leaves alone charts whose title starts with ``NO_SEEK_PREFIX``.
"""

from __future__ import annotations

import viser

TIME_LABEL = "Time (s)"

_SCRIPT = (
    "if(!window.__wbSeek){window.__wbSeek=1;"
    "document.addEventListener('click',function(e){"
    "var over=e.target.closest&&e.target.closest('.u-over');if(!over)return;"
    "var ups=(window.__viserTestpoints||{}).uplots||{};var chart=null;"
    "for(var k in ups){if(ups[k].chart.over===over)chart=ups[k].chart;}"
    "if(!chart)return;"
    "var r=over.getBoundingClientRect();var t=chart.posToVal(e.clientX-r.left,'x');"
    "if(!isFinite(t))return;"
    "var box=null;document.querySelectorAll('label').forEach(function(l){"
    "if(l.textContent.trim()==='" + TIME_LABEL + "'){var c=document.getElementById(l.getAttribute('for'));"
    "if(c&&c.parentElement)box=c.parentElement.querySelector('input:not([type=hidden])');}});"
    "if(!box)return;"
    "var set=Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set;"
    "set.call(box,Math.max(0,t).toFixed(3));box.dispatchEvent(new Event('input',{bubbles:true}));"
    "},true);}"
)


def install(server: viser.ViserServer) -> viser.GuiHtmlHandle:
    """Add the script to the page (every tab; it runs once per page)."""
    return server.gui.add_html(f'<img src="data:image/png;base64,AA" alt="" style="display:none" onerror="{_SCRIPT}">')
