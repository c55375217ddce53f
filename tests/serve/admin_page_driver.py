#!/usr/bin/env python3
"""Drives plm-serve's admin page (web/admin.html) in headless Chromium over
the DevTools protocol, as the admin would: types a wrong token, then the
right one, reads the progress and the session list, and downloads the first
session with the page's Download button.

  admin_page_driver.py CHROMIUM URL OUTDIR TOKEN

Prints one JSON line: {"wrong_token_message", "progress": {id: text},
"rows": [[cells...]], "download": path, "urls": [every URL the page
fetched], "storage": {"local", "session", "cookie"}}; on failure
{"error": ...} and exit 1. Uses browser_driver.py's Chromium launcher.
"""
import json, os, sys, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from browser_driver import launch  # noqa: E402


def wait_for(page, expr, what, seconds=30):
    deadline = time.time() + seconds
    while True:
        v = page.eval(expr)
        if v:
            return v
        if time.time() > deadline:
            raise RuntimeError("timed out waiting for " + what)
        time.sleep(0.05)


def click_element(page, selector):
    box = page.eval("(() => { const r = document.querySelector(%s).getBoundingClientRect();"
                    " return [r.x + r.width / 2, r.y + r.height / 2]; })()" % json.dumps(selector))
    page.click(box[0], box[1])


def type_token(page, token):
    click_element(page, "#token")
    page.call("Input.insertText", text=token)
    click_element(page, "#connect")


def main():
    chromium, url, out, token = sys.argv[1:5]
    proc, page = launch(chromium, url, out)
    try:
        downloads = os.path.join(out, "downloads")
        os.makedirs(downloads, exist_ok=True)
        page.call("Page.setDownloadBehavior", behavior="allow", downloadPath=downloads)
        wait_for(page, "document.readyState === 'complete' && !!document.getElementById('connect')", "the page")
        type_token(page, token + "-wrong")
        wrong = wait_for(page, "document.getElementById('login-error').textContent", "the wrong-token message")
        type_token(page, token)
        wait_for(page, "!document.getElementById('dashboard').hidden && "
                       "document.getElementById('session-rows').children.length > 0", "the dashboard")
        progress = page.eval("Object.fromEntries([...document.querySelectorAll('#progress td')]"
                             ".map((td) => [td.id, td.textContent]))")
        rows = page.eval("[...document.querySelectorAll('#session-rows tr')]"
                         ".map((tr) => [...tr.children].slice(0, 5).map((td) => td.textContent))")
        click_element(page, "#session-rows tr:first-child button")
        deadline = time.time() + 30
        while not [f for f in os.listdir(downloads) if f.endswith(".sqlite")]:
            if time.time() > deadline:
                raise RuntimeError("no download arrived")
            time.sleep(0.1)
        time.sleep(0.3)  # the file is renamed into place when complete
        name = [f for f in os.listdir(downloads) if f.endswith(".sqlite")][0]
        urls = page.eval("performance.getEntriesByType('resource').map((e) => e.name).concat([location.href])")
        storage = page.eval("({local: localStorage.length, session: sessionStorage.length, cookie: document.cookie})")
        print(json.dumps({"wrong_token_message": wrong, "progress": progress, "rows": rows,
                          "download": os.path.join(downloads, name), "urls": urls, "storage": storage}))
    finally:
        proc.kill()
        proc.wait()


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # one line for the test to show
        print(json.dumps({"error": str(e)}))
        sys.exit(1)
