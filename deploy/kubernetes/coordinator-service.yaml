# Headless Service of the coordinator's pod: its DNS name resolves straight to the pod's address
# (no cluster IP, no proxy: DDS speaks UDP between pods) and is the workers' one discovery peer
# (RAMONE_DDS_PEER in worker-deployment.yaml). Published before the pod is ready, so that the
# workers find it as soon as it runs. No ports: DNS is all a headless Service gives here.
apiVersion: v1
kind: Service
metadata:
  name: ramone-coordinator
  namespace: ramone-tune
  labels:
    app.kubernetes.io/name: ramone-tune
    app.kubernetes.io/component: coordinator
spec:
  clusterIP: None
  publishNotReadyAddresses: true
  selector:
    app.kubernetes.io/name: ramone-tune
    app.kubernetes.io/component: coordinator
